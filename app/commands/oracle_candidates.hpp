// app/commands/oracle_candidates.hpp — truth people as person candidates (`headcount eval --oracle`): the tracker and counter alone.
#pragma once
#include <cstdint>
#include <vector>

#include <string>

#include "commands/replay_run.hpp"
#include "firmware/labeling.hpp"
#include "replay/replay_truth.hpp"

namespace hc::app {

// What the ideal front end would hand the tracker, with optional noise. Purpose: to measure how
// much of the count and MOTA error is the tracker's and counter's own, given candidates that are
// right (or right but for a stated noise), and how much is detection's.
struct OracleParams {
  double sigma_d_px = 0;     // Gaussian noise added to each candidate's disparity b f / z, px
  double sigma_uv_px = 0;    // and to its image position (u, v), px
  double min_visible = 0.15; // a person under whom less of their box shows them is not detected
  std::uint64_t seed = 1;    // noise: the same (seed, frame, person) always gives the same draw
};

// One frame. people: the truth rows of the frame; ids (optional, iw x ih): truth/ids, the person
// seen at each pixel (without it everyone in view counts as visible). A person is a candidate when
// their centre of gravity projects inside the image and at least min_visible of their box shows
// them. Returns how many were written (at most capacity, in the order of `people`).
int oracle_candidates(const std::vector<const drivers::TruthTrack*>& people, const std::vector<std::uint16_t>* ids,
                      int iw, int ih, const fw::StereoGeometry& geo, double focal_px, double baseline_mm,
                      const OracleParams& op, std::uint32_t frame, fw::Measurement* out, int capacity);

// "SIGMA_D_PX[,SIGMA_UV_PX]" (the --oracle argument of eval and replay). false on a malformed or
// negative value.
bool parse_oracle_arg(const std::string& v, OracleParams& op);

// Sets o.candidates to feed the truth of o.dir (truth/tracks.csv, and truth/ids where present) to
// the tracker, frame by frame, through oracle_candidates. false with err when the truth is unreadable.
bool use_oracle_candidates(ReplayOptions& o, const OracleParams& op, std::string& err);

}  // namespace hc::app
