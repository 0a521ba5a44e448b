// firmware/shadow.hpp — integer cast-shadow detection, Eq. (1) of Terabayashi et al.
#pragma once
#include <cstdint>
#include <memory>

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
  int gamma_q8 = 768;      // gamma: shadow is at most gamma times darker than the background, 1/256 (3.0)
  int threshold_q8 = 128;  // theta below this = shadow, 1/256
  int max_ratio_q8 = 250;  // shadow is darker than the background: luminance ratio below this, 1/256
};

// Contract: apply() reads the 0/255 mask of the background model in `labels` and rewrites the
// foreground pixels it judges cast shadow to kLabelShadow. No allocation after init.
// Eq. (1) as implemented (docs/vision.md): with r = sum(I)/sum(B) the luminance ratio of frame to
// background, a foreground pixel is a shadow candidate only inside the cone 1/gamma <= r <
// max_ratio (darker than the background, by a bounded ratio); elsewhere theta = infinity.
// Psi = 4 x mean |r(n) - r| over the foreground 8-neighbours n (a shadow darkens a patch evenly),
// Lambda = 8 x sum_c |I_c/sum(I) - B_c/sum(B)| (a shadow keeps the chromaticity; 0 for grey),
// both in 1/256; theta = alpha Psi + beta Lambda + (1-alpha-beta) theta(t-1), where a pixel whose
// previous theta was infinite starts from (alpha Psi + beta Lambda) / (alpha + beta).
// theta < threshold = shadow. With enabled = false apply() leaves the labels unchanged.
class ShadowDetector {
 public:
  ShadowDetector();
  ~ShadowDetector();
  ShadowDetector(ShadowDetector&&) noexcept;
  ShadowDetector& operator=(ShadowDetector&&) noexcept;
  [[nodiscard]] bool init(int width, int height, int channels, const ShadowParams& p);
  void apply(ImageView<const std::uint8_t> frame, ImageView<const std::uint8_t> background,
             ImageView<std::uint8_t> labels);

 private:
  struct State;
  std::unique_ptr<State> s_;  // storage sized and allocated once in init()
};

}  // namespace hc::fw
