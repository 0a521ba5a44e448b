// firmware/bg_depth.hpp — depth test against the background: foreground must stand in front of it.
#pragma once
#include <cstdint>

#include "firmware/image.hpp"

namespace hc::fw {

// Why: a cast shadow, a reflection or a lighting change lies ON a background surface, so its
// disparity is the background's there; a person stands in front of the floor, so every pixel of
// them has a larger disparity than the surface behind it (the ray meets the person first). The
// background's own disparity is matched once, full-frame, on the learned background images, each
// time learning ends. Per frame, a foreground disparity that is not clearly larger than the
// background's at that pixel is dropped: shadows that Eq. (1) missed (soft edges, strong sun, low
// light) and mismatches "behind the wall" both go, and shadows no longer join people in labeling.
struct BgDepthParams {
  bool enabled = true;
  // Keep a pixel only when d > d_background + max(margin_q4, d_background * margin_pct / 100), in
  // 1/16 px. The margin grows with the background's disparity: the matcher's error on the background
  // (about 0.15 px, pixel-locked) matters little near the camera, but far away a person stands only
  // 0.2-0.4 px in front of the floor behind them, and a constant 1/16 px dropped most of them
  // (docs/accuracy.md, session 8).
  int margin_q4 = 0;
  int margin_pct = 2;    // 0..100 (clamped)
  // Only where the background is nearer than a range: far away a person stands too little in front
  // of the surface behind to tell apart (at 16-20 m the test dropped most of a person). Set by the
  // pipeline from max_range_mm and the camera geometry; pixels whose background disparity is below
  // it are kept.
  int min_background_q4 = 0;
};

// disparity_q4 is edited in place; background_q4 == 0 (no background disparity there: no texture,
// occluded) keeps the pixel. Returns the number of pixels dropped. No allocation.
std::uint32_t drop_background_depth(ImageView<std::uint16_t> disparity_q4, ImageView<const std::uint16_t> background_q4,
                                    const BgDepthParams& p);

// What the test did at each pixel, for the vacated-place test of ghost.hpp (which sees only what is
// left): kDepthKept where there is no disparity or it was kept, kDepthOnSurface where it was dropped,
// kDepthBehind where it was dropped and lay more than behind_q4 behind the background (farther:
// something seen through the learned background, which then held what has gone since).
inline constexpr std::uint8_t kDepthKept = 0, kDepthOnSurface = 1, kDepthBehind = 2;
// As above, and writes every pixel of drop_mask (same size as disparity_q4; not written when invalid).
std::uint32_t drop_background_depth(ImageView<std::uint16_t> disparity_q4, ImageView<const std::uint16_t> background_q4,
                                    const BgDepthParams& p, ImageView<std::uint8_t> drop_mask, std::int32_t behind_q4);

}  // namespace hc::fw
