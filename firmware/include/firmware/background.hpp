// firmware/background.hpp — per-pixel adaptive background model with an auto-adaptive threshold (Moro et al.).
#pragma once
#include <cstdint>

#include "firmware/image.hpp"

namespace hc::fw {

struct BackgroundParams {
  int learn_frames = 60;         // frames of initial learning (and after relearn())
  int rate_shift_bg = 5;         // background pixels move 2^-rate_shift_bg of the way per frame
  int rate_shift_fg = 10;        // foreground pixels: much slower
  int min_threshold = 12;        // grey levels: the adaptive threshold never goes below this
  int k_sigma_q4 = 48;           // threshold = k * spread, k in 1/16 (48 = 3.0)
};

// Contract (implemented by the vision issue): init() once; apply() classifies each pixel of
// `frame` (same size/channels as init) into fg_mask (255 foreground, 0 background) and updates
// the model; background() is the current estimate in the frame's layout. No allocation after init.
class BackgroundModel {
 public:
  [[nodiscard]] bool init(int width, int height, int channels, const BackgroundParams& p);
  void apply(ImageView<const std::uint8_t> frame, ImageView<std::uint8_t> fg_mask);
  ImageView<const std::uint8_t> background() const;
  void relearn();
  bool learning() const;

 private:
  struct State;
  State* s_ = nullptr;  // storage owned by the implementation (fixed capacity, allocated once in init)
};

}  // namespace hc::fw
