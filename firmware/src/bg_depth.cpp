// firmware/src/bg_depth.cpp — drops foreground disparities that are not in front of the background surface.
#pragma GCC optimize("O3")
#include "firmware/bg_depth.hpp"

#include <cstring>

#include "firmware/front_vec.hpp"

namespace hc::fw {

namespace {
// The test on x in [lo, hi], branch-free (vectorises; / 100 is a multiply by a constant):
// margin = max(m, b * pct / 100); returns the pixels dropped.
HC_VEC std::uint32_t drop_row(std::uint16_t* __restrict d, const std::uint16_t* __restrict b, int lo, int hi,
                              std::int32_t m, std::int32_t pct_of_b, std::int32_t minb) {
  std::uint32_t row_dropped = 0;
  for (int x = lo; x <= hi; ++x) {
    const std::int32_t dv = d[x], bv = b[x];
    const std::int32_t pct = bv * pct_of_b / 100;  // at most 65535 * 100: fits
    const std::int32_t margin = pct > m ? pct : m;
    const bool drop = dv != 0 && bv >= minb && dv <= bv + margin;
    row_dropped += drop;
    d[x] = static_cast<std::uint16_t>(drop ? 0 : dv);
  }
  return row_dropped;
}
// The same, recording per pixel what was done (kDepth* of bg_depth.hpp) in m.
HC_VEC std::uint32_t drop_row_marked(std::uint16_t* __restrict d, const std::uint16_t* __restrict b,
                                     std::uint8_t* __restrict mk, int lo, int hi, std::int32_t m, std::int32_t pct_of_b,
                                     std::int32_t minb, std::int32_t behind) {
  std::uint32_t row_dropped = 0;
  for (int x = lo; x <= hi; ++x) {
    const std::int32_t dv = d[x], bv = b[x];
    const std::int32_t pct = bv * pct_of_b / 100;
    const std::int32_t margin = pct > m ? pct : m;
    const bool drop = dv != 0 && bv >= minb && dv <= bv + margin;
    const bool far = dv + behind < bv;
    row_dropped += drop;
    mk[x] = static_cast<std::uint8_t>(drop ? (far ? kDepthBehind : kDepthOnSurface) : kDepthKept);
    d[x] = static_cast<std::uint16_t>(drop ? 0 : dv);
  }
  return row_dropped;
}
}  // namespace

std::uint32_t drop_background_depth(ImageView<std::uint16_t> disparity_q4, ImageView<const std::uint16_t> background_q4,
                                    const BgDepthParams& p) {
  return drop_background_depth(disparity_q4, background_q4, p, {}, 0);
}

std::uint32_t drop_background_depth(ImageView<std::uint16_t> disparity_q4, ImageView<const std::uint16_t> background_q4,
                                    const BgDepthParams& p, ImageView<std::uint8_t> drop_mask, std::int32_t behind_q4) {
  const bool marks = drop_mask.valid() && drop_mask.width == disparity_q4.width && drop_mask.height == disparity_q4.height;
  if (marks)
    for (int y = 0; y < drop_mask.height; ++y) std::memset(drop_mask.row(y), kDepthKept, static_cast<std::size_t>(drop_mask.width));
  if (!p.enabled || !disparity_q4.valid() || !background_q4.valid() || background_q4.width != disparity_q4.width ||
      background_q4.height != disparity_q4.height)
    return 0;
  std::uint32_t dropped = 0;
  const int w = disparity_q4.width;
  const std::int32_t pct = p.margin_pct < 0 ? 0 : p.margin_pct > 100 ? 100 : p.margin_pct;
  const std::int32_t minb = p.min_background_q4 > 0 ? p.min_background_q4 : 1;  // b == 0: no background there
  for (int y = 0; y < disparity_q4.height; ++y) {
    std::uint16_t* d = disparity_q4.row(y);
    const std::uint16_t* b = background_q4.row(y);
    int lo = 0, hi = w - 1;  // only the row's extent of disparities (most rows are empty)
    nonzero_extent(d, lo, hi);
    if (lo > hi) continue;
    dropped += marks ? drop_row_marked(d, b, drop_mask.row(y), lo, hi, p.margin_q4, pct, minb, behind_q4 < 0 ? 0 : behind_q4)
                     : drop_row(d, b, lo, hi, p.margin_q4, pct, minb);
  }
  return dropped;
}

}  // namespace hc::fw
