// firmware/stereo.hpp — block-matching stereo, full-frame or restricted to foreground (subtraction stereo).
#pragma once
#include <cstdint>
#include <memory>

#include "firmware/image.hpp"

namespace hc::fw {

struct StereoParams {
  int max_disparity = 64;       // search 0..max_disparity-1, pixels
  int block_radius = 5;         // window (2r+1)^2 of sparse-census Hamming costs, r <= 7
  int uniqueness_pct = 3;       // best cost must beat the second best (non-adjacent) by this margin
  int lr_tolerance_px = 2;      // left-right consistency tolerance
};

// Contract: compute() matches left (8-bit grey) against right. With masks (data != nullptr)
// only left pixels whose mask == kLabelForeground (255) are matched, and only against right
// pixels whose mask == 255; with empty masks it runs full-frame. Output: disparity x 16
// (1/16 px), 0 where there is none (outside the foreground, rejected, or unknown).
// Work grows with matched pixels, not with image area x disparities. No allocation after init.
class StereoMatcher {
 public:
  StereoMatcher();
  ~StereoMatcher();
  StereoMatcher(StereoMatcher&&) noexcept;
  StereoMatcher& operator=(StereoMatcher&&) noexcept;
  [[nodiscard]] bool init(int width, int height, const StereoParams& p);
  void compute(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
               ImageView<const std::uint8_t> left_mask, ImageView<const std::uint8_t> right_mask,
               ImageView<std::uint16_t> disparity_q4);

 private:
  struct State;
  std::unique_ptr<State> s_;  // storage sized and allocated once in init()
};

// RGB8 (or grey, channels == 1) to 8-bit grey, integer BT.601 weights.
void to_gray(ImageView<const std::uint8_t> in, ImageView<std::uint8_t> gray);

}  // namespace hc::fw
