// firmware/src/region_colour.cpp — mean colour of a measurement's pixels.
#pragma GCC optimize("O3")
#include "firmware/region_colour.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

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
// Interleaved colour sixteen pixels (48 bytes) at a time: each pixel's test as a byte mask, spread
// over its three bytes by shuffles, and the masked bytes summed per byte position in 16-bit lanes.
// Lane i of the t-th 16-byte third is channel (16 t + i) % 3. A lane gains at most 255 per block,
// so the lanes are emptied into 32-bit sums every 256 blocks (rows of the box count together).
typedef std::int16_t VecI16x16 __attribute__((vector_size(32)));
typedef std::uint16_t VecU16x16 __attribute__((vector_size(32)));
typedef std::int8_t VecI8x16 __attribute__((vector_size(16)));
typedef std::uint8_t VecU8x16 __attribute__((vector_size(16)));
struct BoxSums {
  VecU16x16 bytes[3] = {}, n = {};
  int blocks = 0;
};
inline __attribute__((always_inline)) void empty_lanes(BoxSums& b, std::uint32_t* sum) {
  for (int t = 0; t < 3; ++t)
    for (int i = 0; i < 16; ++i) sum[(16 * t + i) % 3] += b.bytes[t][i];
  for (int i = 0; i < 16; ++i) sum[3] += b.n[i];
  b = BoxSums{};
}
// Members: lo <= d <= hi, one unsigned compare (lo >= 1 keeps out "no disparity").
inline __attribute__((always_inline)) void colour_block3(const std::uint16_t* d, const std::uint8_t* px, VecU16x16 lo,
                                                          VecU16x16 span, BoxSums& b) {
  VecU16x16 v;
  std::memcpy(&v, d, sizeof v);
  const VecI16x16 ok = reinterpret_cast<VecI16x16>(v - lo <= span);  // -1 or 0 per pixel
  const VecI8x16 ok8 = __builtin_convertvector(ok, VecI8x16);
  const VecI8x16 m[3] = {
      __builtin_shufflevector(ok8, ok8, 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5),
      __builtin_shufflevector(ok8, ok8, 5, 5, 6, 6, 6, 7, 7, 7, 8, 8, 8, 9, 9, 9, 10, 10),
      __builtin_shufflevector(ok8, ok8, 10, 11, 11, 11, 12, 12, 12, 13, 13, 13, 14, 14, 14, 15, 15, 15)};
  for (int t = 0; t < 3; ++t) {
    VecU8x16 p;
    std::memcpy(&p, px + 16 * t, sizeof p);
    b.bytes[t] += __builtin_convertvector(p & reinterpret_cast<VecU8x16>(m[t]), VecU16x16);
  }
  b.n -= reinterpret_cast<VecU16x16>(ok);  // -(-1) = 1 per member pixel
}
// The sums of colour_row_impl<3> over the box's rows y0 .. y1, columns x0 .. x1.
HC_VEC void colour_box3(ImageView<const std::uint8_t> image, ImageView<const std::uint16_t> disparity_q4, int x0, int x1,
                        int y0, int y1, std::int32_t d_q4, std::int32_t tol_q4, std::uint32_t* sum) {
  // |d - d_q4| <= tol_q4 and d != 0 as lo <= d <= hi for 16-bit d.
  const std::int64_t lo = std::max<std::int64_t>(1, std::int64_t{d_q4} - tol_q4);
  const std::int64_t hi = std::min<std::int64_t>(0xFFFF, std::int64_t{d_q4} + tol_q4);
  if (lo > hi) return;  // no disparity can be a member
  BoxSums b;
  const VecU16x16 lov = VecU16x16{} + static_cast<std::uint16_t>(lo), span = VecU16x16{} + static_cast<std::uint16_t>(hi - lo);
  for (int y = y0; y <= y1; ++y) {
    const std::uint16_t* d = disparity_q4.row(y);
    const std::uint8_t* px = image.row(y);
    int x = x0;
    for (; x + 15 <= x1; x += 16) {
      if (b.blocks == 256) empty_lanes(b, sum);
      ++b.blocks;
      colour_block3(d + x, px + 3 * x, lov, span, b);
    }
    if (x <= x1) colour_row_impl<3>(d, px, x, x1, d_q4, tol_q4, sum);
  }
  empty_lanes(b, sum);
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
  if (x0 <= x1 && ch == 3)
    colour_box3(image, disparity_q4, x0, x1, y0, y1, d_q4, tolerance_q4, sum);
  else if (x0 <= x1)
    for (int y = y0; y <= y1; ++y) {
      const std::uint16_t* d = disparity_q4.row(y);
      const std::uint8_t* px = image.row(y);
      if (ch == 1) {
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
