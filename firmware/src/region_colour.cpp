// firmware/src/region_colour.cpp — mean colour of a measurement's pixels.
#pragma GCC optimize("O3")
#include "firmware/region_colour.hpp"

#include <algorithm>
#include <cstdlib>

#include "firmware/front_vec.hpp"

namespace hc::fw {

namespace {
// One row's sums over x in [x0, x1] of the pixels whose disparity is within tol_q4 of d_q4
// (branch-free: vectorises). sum[0..2] per channel (grey: all three the same), sum[3] the count.
template <int Ch>
inline __attribute__((always_inline)) void colour_row_impl(const std::uint16_t* __restrict d,
                                                            const std::uint8_t* __restrict px, int x0, int x1,
                                                            std::int32_t d_q4, std::int32_t tol_q4,
                                                            std::uint32_t* __restrict sum) {
  std::uint32_t s0 = 0, s1 = 0, s2 = 0, n = 0;
  for (int x = x0; x <= x1; ++x) {
    const std::int32_t dd = static_cast<std::int32_t>(d[x]) - d_q4;
    const std::uint32_t ok = (d[x] != 0) & (dd <= tol_q4) & (-dd <= tol_q4);
    const std::uint8_t* p = px + x * Ch;
    s0 += ok * p[0];
    s1 += ok * p[Ch == 3 ? 1 : 0];
    s2 += ok * p[Ch == 3 ? 2 : 0];
    n += ok;
  }
  sum[0] += s0, sum[1] += s1, sum[2] += s2, sum[3] += n;
}
HC_VEC void colour_row3(const std::uint16_t* d, const std::uint8_t* px, int x0, int x1, std::int32_t d_q4,
                        std::int32_t tol_q4, std::uint32_t* sum) {
  colour_row_impl<3>(d, px, x0, x1, d_q4, tol_q4, sum);
}
HC_VEC void colour_row1(const std::uint16_t* d, const std::uint8_t* px, int x0, int x1, std::int32_t d_q4,
                        std::int32_t tol_q4, std::uint32_t* sum) {
  colour_row_impl<1>(d, px, x0, x1, d_q4, tol_q4, sum);
}
}  // namespace

void region_colour(ImageView<const std::uint8_t> image, ImageView<const std::uint16_t> disparity_q4, Measurement& m,
                   int tolerance_q4) {
  m.has_colour = false;
  if (!image.valid() || !disparity_q4.valid() || m.d_q8 <= 0) return;
  const int ch = image.channels;
  const int y0 = std::max<int>(0, m.min_v), y1 = std::min<int>(image.height - 1, m.max_v);
  const int x0 = std::max<int>(0, m.min_u), x1 = std::min<int>(image.width - 1, m.max_u);
  const std::int32_t d_q4 = (m.d_q8 + 8) / 16;
  std::uint32_t sum[4] = {0, 0, 0, 0};  // per channel, then the pixel count
  if (x0 <= x1)
    for (int y = y0; y <= y1; ++y) {
      const std::uint16_t* d = disparity_q4.row(y);
      const std::uint8_t* px = image.row(y);
      if (ch == 3) {
        colour_row3(d, px, x0, x1, d_q4, tolerance_q4, sum);
      } else if (ch == 1) {
        colour_row1(d, px, x0, x1, d_q4, tolerance_q4, sum);
      } else {  // other layouts: the first channel of each pixel
        for (int x = x0; x <= x1; ++x) {
          if (d[x] == 0 || std::abs(static_cast<std::int32_t>(d[x]) - d_q4) > tolerance_q4) continue;
          const std::uint8_t v = px[x * ch];
          sum[0] += v, sum[1] += v, sum[2] += v, ++sum[3];
        }
      }
    }
  const std::uint32_t n = sum[3];
  if (n == 0) return;
  for (int c = 0; c < 3; ++c) m.rgb[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
  m.has_colour = true;
}

}  // namespace hc::fw
