// firmware/subpixel.hpp — per-pixel sub-pixel disparity from SAD costs around the matcher's winner.
#pragma once
#include <cstdint>

#include "firmware/image.hpp"

namespace hc::fw {

// Why: census costs count sign flips of intensity comparisons, which barely change under a shift
// of a fraction of a pixel, so a parabola through census costs is "pixel-locked": on the simulator
// the floor's true 2.5-2.9 px all read 3.0 and the error swings by +-0.2 px with the true fraction.
// A sum of absolute differences changes linearly with a small shift, so an equiangular (V) fit
// through SAD(D-1), SAD(D), SAD(D+1) around the census winner D recovers the fraction. Where the
// SAD minimum is not at D (repetitive texture, occlusion) the census value is kept.
struct SubpixelParams {
  bool enabled = true;
  int radius = 2;  // SAD window (2r+1)^2, r in 1..3
};

// Rewrites every non-zero pixel of disparity_q4 (1/16 px) in place; left/right are the 8-bit grey
// images it was matched on. Pixels within radius + 1 of the border keep their value. No allocation.
// With `near_q4` (same size, e.g. the background's disparity) only pixels within band_q4 of a
// non-zero near_q4 are refined: the ones a depth comparison with it could decide either way.
void refine_subpixel(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                     ImageView<std::uint16_t> disparity_q4, const SubpixelParams& p,
                     ImageView<const std::uint16_t> near_q4 = {}, int band_q4 = 16);

}  // namespace hc::fw
