// firmware/disparity_fill.hpp — full-frame disparity post-pass: outliers and speckles out, gaps filled from the background side.
#pragma once
#include <cstdint>
#include <memory>

#include "firmware/image.hpp"

namespace hc::fw {

// Why, step by step (docs/vision.md, measured in docs/accuracy.md):
// 0. Near the left border the matcher can only try d <= x - r (the right window must stay inside
//    the image); where the truth is larger, the last disparity tried wins and passes the checks
//    although it is not a minimum. Such winners are dropped.
// 1. A winner-take-all matcher's valid disparities carry isolated outliers and sub-pixel noise: a
//    median over the valid values of a small window (filling nothing) removes them, as in
//    Hirschmuller's SGM post-processing.
// 2. Small disconnected blobs (speckles, as OpenCV's filterSpeckles removes) go, so that a wrong
//    island does not seed a fill.
// 3. The matcher leaves a pixel empty where the left-right check or the uniqueness test rejects
//    it: mostly occlusions (background seen by one camera only, beside a nearer object) and weak
//    texture inside a surface. A short run between two valid neighbours of a row (then of a
//    column) takes the SMALLER of the two: inside a surface they agree and the choice hardly
//    matters; at a depth edge the run is the occlusion, and what is occluded is the far side
//    (Hirschmuller's SGM evaluation fills occlusions the same way).
// For full-frame matching (`headcount disparity` without masks, the Middlebury bench); the
// subtraction-stereo pipeline does not use it (a filled occlusion is background, not a person).
struct DisparityFillParams {
  // The matcher's search, for the truncated-search test: its block radius r and max_disparity
  // (StereoParams); max_disparity 0 = no test. Winners with round(d) >= x - r where x - r <
  // max_disparity - 1 are removed.
  int matcher_radius = 5;
  int matcher_max_disparity = 0;
  int median_radius = 2;        // median of the valid values in (2r+1)^2 at each valid pixel, r <= 3; 0 = off
  int speckle_max_px = 100;     // 4-connected blobs smaller than this are removed; 0 = off
  int speckle_diff_q4 = 16;     // neighbours belong to one blob when they differ by at most this (1/16 px)
  int max_gap_px = 16;          // fill invalid runs of at most this many pixels between two valid ones; 0 = off
  bool vertical = true;         // after the rows, the same along columns
  bool borders = true;          // a run that touches the image border takes its one valid neighbour
};

// Defaults: chosen on the Middlebury tsukuba and venus pairs together (docs/accuracy.md has the
// sensitivity); with matcher_max_disparity, median_radius, speckle_max_px, max_gap_px and borders all
// off apply() changes nothing.
// Contract: apply() edits disparity_q4 (disparity x 16, 0 = none) in place, steps 0-3 in order; the
// median of an even count is the mean of the middle two; a filled value is a copy of a valid
// neighbour's.
// Integer only; the work is O(pixels). No allocation after init().
class DisparityFill {
 public:
  DisparityFill();
  ~DisparityFill();
  DisparityFill(DisparityFill&&) noexcept;
  DisparityFill& operator=(DisparityFill&&) noexcept;
  [[nodiscard]] bool init(int width, int height, const DisparityFillParams& p);
  struct Counts {
    std::uint32_t truncated_px = 0; // winners at the border-truncated end of the search, removed
    std::uint32_t median_px = 0;   // pixels the median changed
    std::uint32_t speckle_px = 0;  // pixels removed as speckles
    std::uint32_t filled_px = 0;   // pixels given a disparity
  };
  Counts apply(ImageView<std::uint16_t> disparity_q4);

 private:
  struct State;
  std::unique_ptr<State> s_;  // median copy, flood-fill queue and visited marks, sized once in init()
};

}  // namespace hc::fw
