// firmware/refine.hpp — a region's disparity to 1/256 px by 1D Lucas-Kanade on the grey images.
#pragma once
#include <cstdint>

#include "firmware/image.hpp"
#include "firmware/labeling.hpp"

namespace hc::fw {

// Why: per-pixel sub-pixel fits of matching costs are "pixel-locked" (biased toward whole
// disparities: on the simulator the error swings from -0.13 to +0.21 px with the true fraction).
// At 3 px (a person 10 m away at 320x240) 0.1 px is 3 % of z. The mean over a region does not
// remove a bias that all its pixels share, so the region's disparity is re-estimated from the
// intensities themselves: the shift d that best maps the region's left pixels onto the right image,
//   min over d of  sum (R(x - d, y) - L(x, y))^2,
// by Gauss-Newton steps  delta = sum(gL * e) / sum(gL^2)  with e = R(x - d) - L(x) (R linearly
// interpolated) and gL the left image's horizontal gradient (inverse-compositional form, so the
// gradients are computed once per pixel). Integer arithmetic throughout.
struct RefineParams {
  int iterations = 4;        // Gauss-Newton steps (each stops early below 1/128 px)
  int tolerance_q4 = 16;     // pixels of the box whose own disparity is this close to the region's
  int max_residual = 48;     // grey levels: larger |e| (occlusion edges, another person) are ignored
  int min_pixels = 12;       // fewer usable pixels (or no texture): the region keeps its mean
  int row_step_px = 600;     // regions of more pixels than this use every other row (cost)
};

// Returns the refined disparity (1/256 px), or r.disparity_q8 when the region cannot be refined.
// `disparity_q4` is the matcher's output that labeled the region; left/right are the 8-bit grey
// images it matched. Touches only the region's bounding box; no allocation.
std::int32_t refine_disparity_q8(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                                 ImageView<const std::uint16_t> disparity_q4, const Region& r, const RefineParams& p);

}  // namespace hc::fw
