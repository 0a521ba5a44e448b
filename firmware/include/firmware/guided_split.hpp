// firmware/guided_split.hpp — cuts a candidate that holds two or more tracked people at the columns between their predictions.
#pragma once
#include <cstdint>

#include "firmware/image.hpp"
#include "firmware/labeling.hpp"
#include "firmware/tracker.hpp"

namespace hc::fw {

// Why: two people walking side by side 400-700 mm apart touch in the image and become one region
// that the width cut (split.hpp) does not cut (narrower than split_width_mm) or cuts in the wrong
// place, or the fragment merge glues their pieces together again. Their tracks then share one
// measurement: the occlusion rule predicts both, they drift, die and are reborn (ID switches), or
// one follows the blob and the other is lost. The tracker knows where the two are expected. A
// candidate at least min_width_mm wide (one person is narrower) whose box holds the predictions of
// k >= 2 confirmed tracks, measured within max_misses frames, at its depth (disparity within
// tolerance_q4) and at least min_separation_mm apart across the image, is cut into k pieces at the
// lowest column of its profile between each pair of neighbouring predictions. Each piece keeps the
// candidate's rows and the pixels there whose disparity is within tolerance_q4 of the candidate's,
// and is measured and size-checked as any candidate (measure_region); if any piece fails, the
// candidate stays whole.
struct GuidedSplitParams {
  bool enabled = true;
  int min_width_mm = 650;       // narrower candidates are one person
  int min_separation_mm = 300;  // predictions nearer than this across the image (at the candidate's depth) are one
  int tolerance_q4 = 16;        // a prediction's disparity this near the candidate's, and its pixels', 1/16 px
  int max_misses = 5;           // tracks predicted only for more frames than this do not cut
};

// Rewrites meas[0..n) in place and appends the extra pieces while capacity allows (a candidate that
// cannot be cut within capacity is left whole). Returns the new count; *cuts (if given) is
// incremented per candidate cut. No allocation.
int split_by_tracks(const StereoGeometry& g, const LabelParams& lp, const GuidedSplitParams& p,
                    ImageView<const std::uint16_t> disparity_q4, const TrackPrediction* pred, int n_pred,
                    Measurement* meas, int n, int capacity, std::uint32_t* cuts = nullptr);

}  // namespace hc::fw
