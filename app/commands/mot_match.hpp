// app/commands/mot_match.hpp — one frame of CLEAR-MOT matching for `headcount eval`: last pairs kept, then optimal.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "firmware/assignment.hpp"

namespace hc::app {

struct MotPoint {
  std::int64_t id;
  double x_mm, y_mm, z_mm;
};

// The mapping procedure of Bernardin & Stiefelhagen, "Evaluating multiple object tracking
// performance: the CLEAR MOT metrics" (2008), as py-motmetrics implements it:
//  1. a truth person matched to track h before (in any earlier frame) stays matched to h while h
//     is present and within match_mm of them (so a track hovering between two people does not
//     flip between them and count a switch each time);
//  2. the remaining people and tracks are matched by minimum total 3D distance (<= match_mm);
//  3. a cared-for person matched to a different track than the last one is an ID switch.
// Capacity: kMaxRows people and kMaxCols - people tracks per frame; extra ones are ignored and the
// frame is reported as truncated.
class MotMatcher {
 public:
  static constexpr int kMaxRows = 128, kMaxCols = 256;
  explicit MotMatcher(double match_mm);

  // Fills row_to_hyp[i] (n entries) with the matched track index or -1. care[i] false: a don't-care
  // person (matched, they are neither hit nor false positive; never an ID switch). Returns false if
  // n or m had to be cut to capacity (the first ones are kept).
  bool match(const MotPoint* truth, const bool* care, int& n, const MotPoint* hyp, int& m, int* row_to_hyp);
  long id_switches() const { return idsw_; }

 private:
  double match_mm_;
  long idsw_ = 0;
  std::map<std::int64_t, std::int64_t> last_;  // truth id -> track id it was last matched to
  std::unique_ptr<fw::Assignment<kMaxRows, kMaxCols>> assign_;
  std::vector<std::int64_t> cost_;
};

}  // namespace hc::app
