// firmware/src/refine.cpp — Gauss-Newton refinement of a region's disparity on the grey images.
#pragma GCC optimize("O3")
#include "firmware/refine.hpp"

#include <algorithm>
#include <cstdlib>

#include "firmware/capacity.hpp"

namespace hc::fw {

namespace {
// 3x3 binomial smoothing at an integer position, times 16. Point-sampled or sharp images carry
// detail above the pixel grid's Nyquist limit, which locks linear-interpolation estimates to whole
// pixels; smoothing first removes most of that bias.
inline std::int32_t smooth16(ImageView<const std::uint8_t> im, int x, int y) {
  const std::uint8_t* a = im.row(y - 1) + x;
  const std::uint8_t* b = im.row(y) + x;
  const std::uint8_t* c = im.row(y + 1) + x;
  return (a[-1] + 2 * a[0] + a[1]) + 2 * (b[-1] + 2 * b[0] + b[1]) + (c[-1] + 2 * c[0] + c[1]);
}
}  // namespace

std::int32_t refine_disparity_q8(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                                 ImageView<const std::uint16_t> disparity_q4, const Region& r, const RefineParams& p) {
  const int w = left.width;
  if (!left.valid() || !right.valid() || !disparity_q4.valid() || r.disparity_q8 <= 0 || r.max_u < r.min_u) return r.disparity_q8;
  // Smoothed samples need one pixel of margin, the gradient one more in x.
  const int y0 = std::max<int>(1, r.min_v), y1 = std::min<int>(left.height - 2, r.max_v);
  const int x0 = std::max<int>(2, r.min_u), x1 = std::min<int>(w - 3, r.max_u);
  const std::int32_t mean_q4 = (r.disparity_q8 + 8) / 16;
  const std::int32_t max_e = p.max_residual * 16 * 256;  // residuals are in 1/(16*256) grey levels
  const int vc = (r.cog_v_q4 + 8) / 16;                  // the model's reference row: the region's centre
  // Model: d(y) = d0 + d1 (y - vc), in 1/4096 px (a person's disparity changes from feet to head
  // under a tilted camera; one constant d would be pulled toward the best-textured rows).
  std::int64_t d0_q12 = static_cast<std::int64_t>(r.disparity_q8) * 16, d1_q12 = 0;
  // Large regions (near people at 640x480) use every other row: still hundreds of pixels.
  const int ystep = r.n_px > p.row_step_px ? 2 : 1;
  std::int32_t sl[hc::cap::kMaxWidth], sr[hc::cap::kMaxWidth];  // one row of smoothed samples each
  for (int it = 0; it < p.iterations; ++it) {
    std::int64_t a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0;
    int used = 0;
    for (int y = y0; y <= y1; y += ystep) {
      const std::uint16_t* dq = disparity_q4.row(y);
      const std::int64_t dv = y - vc;
      const std::int32_t d_row_q8 = static_cast<std::int32_t>((d0_q12 + d1_q12 * dv) / 16);
      // The row's smoothed samples once: left at x0-1 .. x1+1, right where x - d lands.
      const int rlo = std::max(1, x0 - (d_row_q8 >> 8) - 1), rhi = std::min(w - 2, x1 - (d_row_q8 >> 8) + 1);
      for (int x = x0 - 1; x <= x1 + 1; ++x) sl[x] = smooth16(left, x, y);
      for (int x = rlo; x <= rhi; ++x) sr[x] = smooth16(right, x, y);
      for (int x = x0; x <= x1; ++x) {
        if (dq[x] == 0 || std::abs(static_cast<std::int32_t>(dq[x]) - mean_q4) > p.tolerance_q4) continue;
        const std::int32_t xr_q8 = x * 256 - d_row_q8;
        if (xr_q8 < 256) continue;
        const std::int32_t xi = xr_q8 >> 8, a = xr_q8 & 255;
        if (xi + 2 >= w || xi < rlo || xi + 1 > rhi) continue;
        const std::int32_t rv = sr[xi] * (256 - a) + sr[xi + 1] * a;
        const std::int32_t e = rv - sl[x] * 256;
        if (e > max_e || e < -max_e) continue;
        const std::int64_t g = sl[x + 1] - sl[x - 1];  // 2 * 16 * gradient
        const std::int64_t gg = g * g, ge = g * e;
        a00 += gg;
        a01 += gg * dv;
        a11 += gg * dv * dv;
        b0 += ge;
        b1 += ge * dv;
        ++used;
      }
    }
    if (used < p.min_pixels || a00 < static_cast<std::int64_t>(used) * 4 * 256) break;
    // Normal equations A (delta0, delta1) = 32 b (e = g * delta_q12 / 32). Scale the sums down so
    // that the 2x2 solve's products stay inside 64 bits.
    std::int64_t big = std::max({a00, a11, std::abs(a01), std::abs(b0), std::abs(b1)});
    int sh = 0;
    while ((big >> sh) >= (std::int64_t{1} << 27)) ++sh;
    a00 >>= sh, a01 >>= sh, a11 >>= sh, b0 >>= sh, b1 >>= sh;
    const std::int64_t det = a00 * a11 - a01 * a01;
    std::int64_t delta0_q12, delta1_q12;
    if (det > 0 && a11 > 0 && det > a00 * a11 / 64) {
      delta0_q12 = 32 * (b0 * a11 - b1 * a01) / det;
      delta1_q12 = 32 * (a00 * b1 - a01 * b0) / det;
    } else {  // one row, or no spread in y: the constant model alone
      delta0_q12 = a00 > 0 ? 32 * b0 / a00 : 0;
      delta1_q12 = 0;
    }
    delta0_q12 = std::clamp<std::int64_t>(delta0_q12, -2048, 2048);
    delta1_q12 = std::clamp<std::int64_t>(delta1_q12, -64, 64);
    d0_q12 += delta0_q12;
    d1_q12 += delta1_q12;
    if (d0_q12 <= 0) return r.disparity_q8;
    if (std::abs(delta0_q12) <= 32 && std::abs(delta1_q12) <= 1) break;
  }
  const std::int32_t d_q8 = static_cast<std::int32_t>(d0_q12 / 16);
  // A refinement that walked more than the pixel tolerance away has locked onto something else.
  if (std::abs(d_q8 - r.disparity_q8) > p.tolerance_q4 * 16) return r.disparity_q8;
  return d_q8;
}

}  // namespace hc::fw
