// firmware/src/region_colour.cpp — mean colour of a measurement's pixels.
#pragma GCC optimize("O3")
#include "firmware/region_colour.hpp"

#include <algorithm>
#include <cstdlib>

namespace hc::fw {

void region_colour(ImageView<const std::uint8_t> image, ImageView<const std::uint16_t> disparity_q4, Measurement& m,
                   int tolerance_q4) {
  m.has_colour = false;
  if (!image.valid() || !disparity_q4.valid() || m.d_q8 <= 0) return;
  const int ch = image.channels;
  const int y0 = std::max<int>(0, m.min_v), y1 = std::min<int>(image.height - 1, m.max_v);
  const int x0 = std::max<int>(0, m.min_u), x1 = std::min<int>(image.width - 1, m.max_u);
  const std::int32_t d_q4 = (m.d_q8 + 8) / 16;
  std::uint32_t sum[3] = {0, 0, 0}, n = 0;
  for (int y = y0; y <= y1; ++y) {
    const std::uint16_t* d = disparity_q4.row(y);
    const std::uint8_t* px = image.row(y);
    for (int x = x0; x <= x1; ++x) {
      if (d[x] == 0 || std::abs(static_cast<std::int32_t>(d[x]) - d_q4) > tolerance_q4) continue;
      const std::uint8_t* p = px + x * ch;
      sum[0] += p[0];
      sum[1] += p[ch == 3 ? 1 : 0];
      sum[2] += p[ch == 3 ? 2 : 0];
      ++n;
    }
  }
  if (n == 0) return;
  for (int c = 0; c < 3; ++c) m.rgb[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
  m.has_colour = true;
}

}  // namespace hc::fw
