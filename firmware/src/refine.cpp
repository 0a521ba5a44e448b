// firmware/src/refine.cpp — Gauss-Newton refinement of a region's disparity on the grey images.
#pragma GCC optimize("O3")
#include "firmware/refine.hpp"

#include <algorithm>
#include <cstdlib>

#include "firmware/capacity.hpp"
#include "firmware/front_vec.hpp"

namespace hc::fw {

namespace {
// 3x3 binomial smoothing (times 16) of row y at x in [lo, hi]: point-sampled or sharp images carry
// detail above the pixel grid's Nyquist limit, which locks linear-interpolation estimates to whole
// pixels; smoothing first removes most of that bias. Separable, (1 2 1) down the columns, then
// across: the same integer sums as the 3x3 kernel, vectorised. Needs columns lo - 1 .. hi + 1.
HC_VEC void smooth_row16(const std::uint8_t* __restrict a, const std::uint8_t* __restrict b,
                         const std::uint8_t* __restrict c, int lo, int hi, std::int32_t* __restrict out) {
  std::int32_t v[hc::cap::kMaxWidth + 2];  // column sums of x in lo - 1 .. hi + 1, at v[x - lo + 1]
  const int n = hi - lo + 3;
  a += lo - 1, b += lo - 1, c += lo - 1;
  for (int i = 0; i < n; ++i) v[i] = a[i] + 2 * b[i] + c[i];
  for (int i = 0; i + 2 < n; ++i) out[lo + i] = v[i] + 2 * v[i + 1] + v[i + 2];
}

// One row's Gauss-Newton sums over x in [lo, hi]: pixels whose own disparity is within tol_q4 of the
// region's and whose residual e = R(x - d) - L(x) is within max_e; g is 2 * 16 * the left gradient.
// sr holds the right row's smoothed samples; x - d lands at its whole pixel x + k.
struct RowSums {
  std::int64_t gg = 0, ge = 0;
  int used = 0;
};
HC_VEC RowSums row_sums(const std::uint16_t* __restrict dq, const std::int32_t* __restrict sl,
                        const std::int32_t* __restrict sr, int k, int lo, int hi, std::int32_t a, std::int32_t mean_q4,
                        std::int32_t tol_q4, std::int32_t max_e) {
  std::int64_t gg = 0, ge = 0;
  int used = 0;
  for (int x = lo; x <= hi; ++x) {
    const std::int32_t dd = static_cast<std::int32_t>(dq[x]) - mean_q4;
    const std::int32_t rv = sr[x + k] * (256 - a) + sr[x + k + 1] * a;
    const std::int32_t e = rv - sl[x] * 256;
    const bool ok = (dq[x] != 0) & (dd <= tol_q4) & (-dd <= tol_q4) & (e <= max_e) & (e >= -max_e);
    const std::int32_t g = ok ? sl[x + 1] - sl[x - 1] : 0;  // |g| <= 16 * 255: g * g fits 32 bits
    gg += g * g;
    ge += static_cast<std::int64_t>(g) * e;
    used += ok;
  }
  return {gg, ge, used};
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
      if (x0 - 1 <= x1 + 1) smooth_row16(left.row(y - 1), left.row(y), left.row(y + 1), x0 - 1, x1 + 1, sl);
      if (rlo <= rhi) smooth_row16(right.row(y - 1), right.row(y), right.row(y + 1), rlo, rhi, sr);
      // x - d lands at xi = x + k, fraction a (both constant along the row); the right samples
      // xi and xi + 1 exist for x in [lo, hi].
      const std::int32_t k = (-d_row_q8) >> 8, a = (-d_row_q8) & 255;
      const int lo = std::max(x0, rlo - k), hi = std::min(x1, rhi - 1 - k);
      if (lo > hi) continue;
      const RowSums rs = row_sums(dq, sl, sr, k, lo, hi, a, mean_q4, p.tolerance_q4, max_e);
      a00 += rs.gg;  // the sums of gg dv and gg dv^2 of a row are its sum of gg times dv, dv^2
      a01 += rs.gg * dv;
      a11 += rs.gg * dv * dv;
      b0 += rs.ge;
      b1 += rs.ge * dv;
      used += rs.used;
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
