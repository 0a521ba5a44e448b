// firmware/src/subpixel.cpp — equiangular sub-pixel fit on SAD costs at the census winner and its neighbours.
#pragma GCC optimize("O3")
#include "firmware/subpixel.hpp"

#include <algorithm>
#include <cstdlib>

namespace hc::fw {

void refine_subpixel(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                     ImageView<std::uint16_t> disparity_q4, const SubpixelParams& p,
                     ImageView<const std::uint16_t> near_q4, int band_q4) {
  if (!p.enabled || !left.valid() || !right.valid() || !disparity_q4.valid()) return;
  const bool only_near = near_q4.valid() && near_q4.width == disparity_q4.width && near_q4.height == disparity_q4.height;
  const int r = std::clamp(p.radius, 1, 3);
  const int w = left.width, h = left.height;
  for (int y = r; y < h - r; ++y) {
    std::uint16_t* out = disparity_q4.row(y);
    const std::uint16_t* nr = only_near ? near_q4.row(y) : nullptr;
    int lo = r, hi = w - r - 1;  // the row's extent of disparities (most rows are empty)
    nonzero_extent(out, lo, hi);
    for (int x = lo; x <= hi; ++x) {
      if (x + 4 <= hi + 1 && zero_u16x4(out + x)) {  // skip four empty pixels at a time
        x += 3;
        continue;
      }
      if (out[x] == 0) continue;
      if (nr && (nr[x] == 0 || std::abs(static_cast<int>(out[x]) - nr[x]) > band_q4)) continue;
      const int D = (out[x] + 8) >> 4;
      if (x - r - D - 1 < 0) continue;  // the right window at D + 1 must be inside the image
      std::int32_t s[3] = {0, 0, 0};    // SAD at D - 1, D, D + 1
      for (int j = -r; j <= r; ++j) {
        const std::uint8_t* L = left.row(y + j) + x;
        const std::uint8_t* R = right.row(y + j) + x - D;
        for (int i = -r; i <= r; ++i) {
          const int l = L[i];
          s[0] += std::abs(l - R[i + 1]);
          s[1] += std::abs(l - R[i]);
          s[2] += std::abs(l - R[i - 1]);
        }
      }
      if (s[1] > s[0] || s[1] > s[2]) continue;  // SAD disagrees with census: keep the census value
      const int den = std::max(s[0] - s[1], s[2] - s[1]);
      if (den <= 0) continue;
      // offset = (s- - s+) / (2 max(s- - s0, s+ - s0)) px; in 1/16: 8 (s- - s+) / den, rounded.
      const int num = 8 * (s[0] - s[2]);
      const int off = std::clamp((num + (num >= 0 ? den / 2 : -den / 2)) / den, -8, 8);
      out[x] = static_cast<std::uint16_t>(std::max(1, D * 16 + off));
    }
  }
}

}  // namespace hc::fw
