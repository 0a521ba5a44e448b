// firmware/shadow.hpp — integer cast-shadow detection, Eq. (1) of Terabayashi et al.
#pragma once
#include <cstdint>

#include "firmware/image.hpp"

namespace hc::fw {

// CDnet labels, used for every mask the segmentation produces.
inline constexpr std::uint8_t kLabelBackground = 0;
inline constexpr std::uint8_t kLabelShadow = 50;
inline constexpr std::uint8_t kLabelForeground = 255;

struct ShadowParams {
  bool enabled = true;
  int alpha_q8 = 102;      // alpha of Eq. (1), 1/256
  int beta_q8 = 102;       // beta of Eq. (1), 1/256
  int gamma_q8 = 512;      // gamma: shadow is at most gamma times darker than the background, 1/256
  int threshold_q8 = 128;  // theta below this = shadow, 1/256
};

// Contract: apply() reads the 0/255 mask of the background model in `labels` and rewrites the
// foreground pixels it judges cast shadow to kLabelShadow. No allocation after init.
class ShadowDetector {
 public:
  [[nodiscard]] bool init(int width, int height, int channels, const ShadowParams& p);
  void apply(ImageView<const std::uint8_t> frame, ImageView<const std::uint8_t> background,
             ImageView<std::uint8_t> labels);

 private:
  struct State;
  State* s_ = nullptr;
};

}  // namespace hc::fw
