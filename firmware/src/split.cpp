// firmware/src/split.cpp — column-profile splitting of regions that hold several people side by side.
#pragma GCC optimize("O3")
#include "firmware/split.hpp"

#include <algorithm>
#include <cstdlib>

#include "firmware/capacity.hpp"

namespace hc::fw {
namespace {

// Statistics of the region's pixels within columns [u0, u1] (same membership rule as the split).
Region piece_stats(ImageView<const std::uint16_t> disp, const Region& r, int u0, int u1, int tol_q4) {
  const std::int32_t mean_q4 = (r.disparity_q8 + 8) / 16;
  Region out;
  out.min_u = static_cast<std::int16_t>(u1);
  out.max_u = static_cast<std::int16_t>(u0);
  out.min_v = r.max_v;
  out.max_v = r.min_v;
  std::int64_t su = 0, sv = 0, sd = 0;
  for (int y = r.min_v; y <= r.max_v; ++y) {
    const std::uint16_t* d = disp.row(y);
    for (int x = u0; x <= u1; ++x) {
      if (d[x] == 0 || std::abs(static_cast<std::int32_t>(d[x]) - mean_q4) > tol_q4) continue;
      ++out.n_px;
      su += x;
      sv += y;
      sd += d[x];
      out.min_u = std::min<std::int16_t>(out.min_u, static_cast<std::int16_t>(x));
      out.max_u = std::max<std::int16_t>(out.max_u, static_cast<std::int16_t>(x));
      out.min_v = std::min<std::int16_t>(out.min_v, static_cast<std::int16_t>(y));
      out.max_v = std::max<std::int16_t>(out.max_v, static_cast<std::int16_t>(y));
    }
  }
  if (out.n_px == 0) return out;
  out.cog_u_q4 = static_cast<std::int32_t>((su * 16 + out.n_px / 2) / out.n_px);
  out.cog_v_q4 = static_cast<std::int32_t>((sv * 16 + out.n_px / 2) / out.n_px);
  out.disparity_q8 = static_cast<std::int32_t>((sd * 16 + out.n_px / 2) / out.n_px);
  return out;
}

}  // namespace

int split_wide_regions(const StereoGeometry& g, ImageView<const std::uint16_t> disparity_q4, const SplitParams& p,
                       Region* regions, int n, int capacity) {
  if (p.split_width_mm <= 0 || p.person_width_mm <= 0 || !disparity_q4.valid()) return n;
  std::int32_t profile[hc::cap::kMaxWidth];
  const int n_in = n;
  for (int i = 0; i < n_in; ++i) {
    const Region r = regions[i];
    const int bw = r.max_u - r.min_u + 1;
    const std::int32_t width_mm = pixels_to_mm_q8(g, bw, r.disparity_q8);
    if (width_mm <= p.split_width_mm || bw < 4) continue;
    const int k = std::clamp((width_mm + p.person_width_mm / 2) / p.person_width_mm, 2, kMaxPieces);
    if (n + k - 1 > capacity) continue;
    const std::int32_t mean_q4 = (r.disparity_q8 + 8) / 16;
    for (int x = 0; x < bw; ++x) profile[x] = 0;
    for (int y = r.min_v; y <= r.max_v; ++y) {
      const std::uint16_t* d = disparity_q4.row(y);
      for (int x = r.min_u; x <= r.max_u; ++x)
        profile[x - r.min_u] += d[x] != 0 && std::abs(static_cast<std::int32_t>(d[x]) - mean_q4) <= p.tolerance_q4;
    }
    // Cuts: the lowest smoothed column within +-1/4 piece of each even cut.
    int cuts[kMaxPieces + 1];
    cuts[0] = 0;
    cuts[k] = bw;
    for (int c = 1; c < k; ++c) {
      const int centre = c * bw / k, half = std::max(1, bw / (4 * k));
      int best = centre;
      std::int32_t best_v = 1 << 30;
      for (int x = std::max(cuts[c - 1] + 1, centre - half); x <= std::min(bw - 2, centre + half); ++x) {
        const std::int32_t v = profile[x - 1 > 0 ? x - 1 : 0] + 2 * profile[x] + profile[x + 1];
        if (v < best_v) {
          best_v = v;
          best = x;
        }
      }
      cuts[c] = best;
    }
    // Pieces: the first replaces the region, the others are appended; empty pieces are skipped.
    int written = 0;
    for (int c = 0; c < k; ++c) {
      const Region piece = piece_stats(disparity_q4, r, r.min_u + cuts[c], r.min_u + cuts[c + 1] - 1, p.tolerance_q4);
      if (piece.n_px == 0) continue;
      if (written == 0)
        regions[i] = piece;
      else
        regions[n++] = piece;
      ++written;
    }
  }
  return n;
}

}  // namespace hc::fw
