// firmware/src/bg_depth.cpp — drops foreground disparities that are not in front of the background surface.
#pragma GCC optimize("O3")
#include "firmware/bg_depth.hpp"

#include "firmware/front_vec.hpp"

namespace hc::fw {

namespace {
// The default test on x in [lo, hi] (a constant margin), branch-free: returns the pixels dropped.
HC_VEC std::uint32_t drop_row(std::uint16_t* __restrict d, const std::uint16_t* __restrict b, int lo, int hi,
                              std::int32_t m, std::int32_t minb) {
  std::uint32_t row_dropped = 0;
  for (int x = lo; x <= hi; ++x) {
    const std::int32_t dv = d[x], bv = b[x];
    const bool drop = dv != 0 && bv >= minb && dv <= bv + m;
    row_dropped += drop;
    d[x] = static_cast<std::uint16_t>(drop ? 0 : dv);
  }
  return row_dropped;
}
}  // namespace

std::uint32_t drop_background_depth(ImageView<std::uint16_t> disparity_q4, ImageView<const std::uint16_t> background_q4,
                                    const BgDepthParams& p) {
  if (!p.enabled || !disparity_q4.valid() || !background_q4.valid() || background_q4.width != disparity_q4.width ||
      background_q4.height != disparity_q4.height)
    return 0;
  std::uint32_t dropped = 0;
  const int w = disparity_q4.width;
  for (int y = 0; y < disparity_q4.height; ++y) {
    std::uint16_t* d = disparity_q4.row(y);
    const std::uint16_t* b = background_q4.row(y);
    if (p.margin_pct == 0) {  // the default: a constant margin, branch-free (vectorises)
      const std::int32_t m = p.margin_q4, minb = p.min_background_q4 > 0 ? p.min_background_q4 : 1;
      int lo = 0, hi = w - 1;  // only the row's extent of disparities (most rows are empty)
      nonzero_extent(d, lo, hi);
      if (lo <= hi) dropped += drop_row(d, b, lo, hi, m, minb);
      continue;
    }
    for (int x = 0; x < w; ++x) {
      if (d[x] == 0 || b[x] == 0 || b[x] < p.min_background_q4) continue;
      const std::int32_t pct = b[x] * p.margin_pct / 100;
      const std::int32_t margin = pct > p.margin_q4 ? pct : p.margin_q4;
      if (static_cast<std::int32_t>(d[x]) <= b[x] + margin) {
        d[x] = 0;
        ++dropped;
      }
    }
  }
  return dropped;
}

}  // namespace hc::fw
