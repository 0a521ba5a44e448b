// firmware/src/split.cpp — splitting regions that hold several people: side by side (width), one behind another (rows, columns).
#pragma GCC optimize("O3")
#include "firmware/split.hpp"

#include <algorithm>
#include <cstdlib>

#include "firmware/capacity.hpp"

namespace hc::fw {

Region piece_stats(ImageView<const std::uint16_t> disp, int u0, int u1, int v0, int v1, std::int32_t lo_q4,
                   std::int32_t hi_q4) {
  Region out;
  out.min_u = static_cast<std::int16_t>(u1);
  out.max_u = static_cast<std::int16_t>(u0);
  out.min_v = static_cast<std::int16_t>(v1);
  out.max_v = static_cast<std::int16_t>(v0);
  std::int64_t su = 0, sv = 0, sd = 0;
  for (int y = v0; y <= v1; ++y) {
    const std::uint16_t* d = disp.row(y);
    for (int x = u0; x <= u1; ++x) {
      if (d[x] == 0 || d[x] < lo_q4 || d[x] > hi_q4) continue;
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

void column_profile(ImageView<const std::uint16_t> disp, int u0, int u1, int v0, int v1, std::int32_t mean_q4,
                    int tolerance_q4, std::int32_t* profile) {
  for (int x = 0; x <= u1 - u0; ++x) profile[x] = 0;
  for (int y = v0; y <= v1; ++y) {
    const std::uint16_t* d = disp.row(y);
    for (int x = u0; x <= u1; ++x)
      profile[x - u0] += d[x] != 0 && std::abs(static_cast<std::int32_t>(d[x]) - mean_q4) <= tolerance_q4;
  }
}

int lowest_column(const std::int32_t* profile, int lo, int hi, int fallback) {
  int best = fallback;
  std::int32_t best_v = 1 << 30;
  for (int x = lo; x <= hi; ++x) {
    const std::int32_t v = profile[x - 1 > 0 ? x - 1 : 0] + 2 * profile[x] + profile[x + 1];
    if (v < best_v) {
      best_v = v;
      best = x;
    }
  }
  return best;
}

namespace {

// The members of a region for both depth cuts: disparities within tolerance_q4 of its mean,
// lo <= d <= lo + span tested by one unsigned compare (lo >= 1 keeps out "no disparity").
struct Members {
  std::uint32_t lo_q4, span;
  Members(const Region& r, int tolerance_q4) {
    const std::int32_t mean_q4 = (r.disparity_q8 + 8) / 16;
    lo_q4 = static_cast<std::uint32_t>(std::max(1, mean_q4 - tolerance_q4));
    span = static_cast<std::uint32_t>(mean_q4 + tolerance_q4) - lo_q4;
  }
  std::uint32_t has(std::uint32_t v) const { return v - lo_q4 <= span; }
};

// Best cut k (first index of the second part) of a profile given as prefix sums of member
// disparities and counts, n entries: the largest between-part variance (Otsu), step^2 c1 c2 / (c1 + c2).
// want_second_nearer: only cuts whose second part has the larger disparity; else either order.
// Returns -1 when no cut leaves min_px pixels on both sides with a step.
int best_depth_cut(const std::int64_t* sum_q4, const std::int32_t* cnt, int n, int min_px, bool want_second_nearer) {
  int best_k = -1;
  std::int64_t best_score = 0;
  for (int k = 1; k < n; ++k) {
    const std::int32_t c1 = cnt[k], c2 = cnt[n] - cnt[k];
    if (c1 < min_px || c2 < min_px) continue;
    const std::int64_t s1 = sum_q4[k], s2 = sum_q4[n] - sum_q4[k];
    // second mean - first mean = s2/c2 - s1/c1 = (s2 c1 - s1 c2) / (c2 c1), here in 1/256 of a q4 step
    std::int64_t num = s2 * c1 - s1 * c2;
    if (num <= 0) {
      if (want_second_nearer) continue;
      num = -num;
    }
    const std::int64_t step_q12 = num * 256 / (std::int64_t{c2} * c1);  // < 2^18: d_q4 < 2^10
    const std::int64_t score = step_q12 * step_q12 * c1 / (c1 + c2) * c2;  // < 2^36 * 2^19
    if (score > best_score) {
      best_score = score;
      best_k = k;
    }
  }
  return best_k;
}

// z = b f / d in mm for a disparity in 1/16 px (> 0).
std::int64_t depth_mm_q4(const StereoGeometry& g, std::int32_t d_q4) {
  const std::int64_t bf_q16 = g.baseline_q8 * g.focal_q8;  // z_mm = bf_q16 / (256 d_q8) = bf_q16 / (4096 d_q4)
  return bf_q16 / (std::int64_t{4096} * d_q4);
}

// Distance along the floor from the camera to the point seen at row v_q4 (1/16 px) of the image's
// centre column with disparity d_q4 (> 0), mm: its component along floor_fwd (the x term is
// dropped: the centre column, x = 0). A level camera gives z itself.
std::int64_t floor_range_mm_q4(const StereoGeometry& g, const SplitParams::FloorForward& f, std::int32_t v_q4,
                               std::int32_t d_q4) {
  const std::int64_t z = depth_mm_q4(g, d_q4);
  const std::int64_t y = g.baseline_q8 * (v_q4 - g.cy_q4) / (std::int64_t{256} * d_q4);  // y = b (v - v0) / d
  return (y * f.fy + z * f.fz) / f.norm;
}

}  // namespace

void set_floor_forward(const std::int32_t up_q12[3], SplitParams& p) {
  // fwd = (0, 0, 1) - up_z up, x 4096^2: (-up_z up_x, -up_z up_y, 4096^2 - up_z^2); its length by
  // Newton's integer square root from max(|fy|, fz), at most a factor sqrt(2) below it.
  const std::int64_t uz = up_q12[2];
  const std::int64_t fy = -uz * up_q12[1], fz = std::int64_t{4096} * 4096 - uz * uz;
  const std::int64_t norm2 = fy * fy + fz * fz;
  if (norm2 <= 0) return;
  std::int64_t norm = std::max(std::abs(fy), fz);
  for (int i = 0; i < 6; ++i) norm = (norm + norm2 / norm) / 2;
  p.floor_fwd = {fy, fz, norm};
}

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
    column_profile(disparity_q4, r.min_u, r.max_u, r.min_v, r.max_v, mean_q4, p.tolerance_q4, profile);
    // Cuts: the lowest smoothed column within +-1/4 piece of each even cut.
    int cuts[kMaxPieces + 1];
    cuts[0] = 0;
    cuts[k] = bw;
    for (int c = 1; c < k; ++c) {
      const int centre = c * bw / k, half = std::max(1, bw / (4 * k));
      cuts[c] = lowest_column(profile, std::max(cuts[c - 1] + 1, centre - half), std::min(bw - 2, centre + half), centre);
    }
    // Pieces: the first replaces the region, the others are appended; empty pieces are skipped.
    int written = 0;
    for (int c = 0; c < k; ++c) {
      const Region piece = piece_stats(disparity_q4, r.min_u + cuts[c], r.min_u + cuts[c + 1] - 1, r.min_v, r.max_v,
                                       mean_q4 - p.tolerance_q4, mean_q4 + p.tolerance_q4);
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

int split_depth_layers(const StereoGeometry& g, ImageView<const std::uint16_t> disparity_q4, const SplitParams& p,
                       Region* regions, int n, int capacity) {
  if (p.split_depth_mm <= 0 || !disparity_q4.valid()) return n;
  // Per row of the box: sum and count of member disparities; prefix sums give both parts of a cut.
  std::int64_t sum_q4[hc::cap::kMaxHeight + 1];
  std::int32_t cnt[hc::cap::kMaxHeight + 1];
  const int n_in = n;
  for (int i = 0; i < n_in && n < capacity; ++i) {
    const Region r = regions[i];
    if (r.n_px < 2 * p.min_piece_px || r.max_v - r.min_v < 4) continue;
    const int rows = r.max_v - r.min_v + 1;
    // Shorter than 1.2 m (box height at its depth): at most one person's upper body.
    if (pixels_to_mm_q8(g, rows, r.disparity_q8) < kDepthCutMinHeightMm) continue;
    const Members members(r, p.tolerance_q4);
    sum_q4[0] = 0;
    cnt[0] = 0;
    for (int k = 0; k < rows; ++k) {
      const std::uint16_t* d = disparity_q4.row(r.min_v + k);
      std::uint32_t s = 0, c = 0;  // a row holds at most kMaxWidth disparities < 2^16: no overflow
      for (int x = r.min_u; x <= r.max_u; ++x) {
        const std::uint32_t v = d[x];
        const std::uint32_t in = members.has(v);
        s += in * v;
        c += in;
      }
      sum_q4[k + 1] = sum_q4[k] + s;
      cnt[k + 1] = cnt[k] + c;
    }
    // The cut (first row of the lower part) that best separates two depths, the lower part nearer
    // (Otsu). The raw largest step is not used: it is won by a few noisy rows at the top (a hair of
    // the one behind).
    const int best_k = best_depth_cut(sum_q4, cnt, rows, p.min_piece_px, true);
    if (best_k < 0) continue;
    const std::int32_t upper_q4 = static_cast<std::int32_t>(sum_q4[best_k] / cnt[best_k]);
    const std::int32_t lower_q4 =
        static_cast<std::int32_t>((sum_q4[rows] - sum_q4[best_k]) / (cnt[rows] - cnt[best_k]));
    if (upper_q4 <= 0 || lower_q4 <= upper_q4) continue;
    // Each part's distance along the floor at its mean row; the upper part must be farther by
    // split_depth_mm (camera z would hide part of the gap under a tilt: split.hpp).
    std::int64_t row_sum_up = 0, row_sum_lo = 0;
    for (int k = 0; k < rows; ++k) (k < best_k ? row_sum_up : row_sum_lo) += std::int64_t{k} * (cnt[k + 1] - cnt[k]);
    const auto mean_v_q4 = [&](std::int64_t row_sum, std::int32_t c) {
      return static_cast<std::int32_t>((row_sum * 16 + c / 2) / c) + r.min_v * 16;
    };
    const std::int32_t up_v_q4 = mean_v_q4(row_sum_up, cnt[best_k]);
    const std::int32_t lo_v_q4 = mean_v_q4(row_sum_lo, cnt[rows] - cnt[best_k]);
    if (floor_range_mm_q4(g, p.floor_fwd, up_v_q4, upper_q4) - floor_range_mm_q4(g, p.floor_fwd, lo_v_q4, lower_q4) <
        p.split_depth_mm)
      continue;
    // Each part: its own rows, and the pixels there nearer its own mean than the other's (the rest,
    // e.g. the one behind seen beside the head of the one in front, are left out: cleaner centres).
    const int tol_q4 = std::max(1, (lower_q4 - upper_q4) / 2);
    const int cut_v = r.min_v + best_k;
    const Region up = piece_stats(disparity_q4, r.min_u, r.max_u, r.min_v, cut_v - 1, upper_q4 - tol_q4, upper_q4 + tol_q4);
    const Region lo = piece_stats(disparity_q4, r.min_u, r.max_u, cut_v, r.max_v, lower_q4 - tol_q4, lower_q4 + tol_q4);
    if (up.n_px < p.min_piece_px || lo.n_px < p.min_piece_px) continue;
    regions[i] = lo;
    regions[n++] = up;
  }
  return n;
}

int split_depth_sides(const StereoGeometry& g, ImageView<const std::uint16_t> disparity_q4, const SplitParams& p,
                      Region* regions, int n, int capacity) {
  if (p.side_depth_mm <= 0 || !disparity_q4.valid()) return n;
  // Per column of the box: sum and count of member disparities; prefix sums give both parts of a cut.
  std::int64_t sum_q4[hc::cap::kMaxWidth + 1];
  std::int32_t cnt[hc::cap::kMaxWidth + 1];
  const int n_in = n;
  for (int i = 0; i < n_in && n < capacity; ++i) {
    const Region r = regions[i];
    if (r.n_px < 2 * p.min_piece_px || r.max_u - r.min_u < 4) continue;
    const int cols = r.max_u - r.min_u + 1;
    const Members members(r, p.tolerance_q4);
    for (int k = 0; k <= cols; ++k) {
      sum_q4[k] = 0;
      cnt[k] = 0;
    }
    for (int y = r.min_v; y <= r.max_v; ++y) {
      const std::uint16_t* d = disparity_q4.row(y) + r.min_u;
      for (int k = 0; k < cols; ++k) {
        const std::uint32_t v = d[k];
        const std::uint32_t in = members.has(v);
        sum_q4[k + 1] += in * v;
        cnt[k + 1] += static_cast<std::int32_t>(in);
      }
    }
    for (int k = 1; k <= cols; ++k) {
      sum_q4[k] += sum_q4[k - 1];
      cnt[k] += cnt[k - 1];
    }
    const int best_k = best_depth_cut(sum_q4, cnt, cols, p.min_piece_px, false);
    if (best_k < 0) continue;
    const std::int32_t left_q4 = static_cast<std::int32_t>(sum_q4[best_k] / cnt[best_k]);
    const std::int32_t right_q4 =
        static_cast<std::int32_t>((sum_q4[cols] - sum_q4[best_k]) / (cnt[cols] - cnt[best_k]));
    if (left_q4 <= 0 || right_q4 <= 0 || left_q4 == right_q4) continue;
    // Two depths, and a step the matcher's error does not make: far away one person's halves may
    // differ by 0.2-0.3 px (the pixel-locked error of a few columns), which is metres there.
    if (std::abs(right_q4 - left_q4) < p.side_min_step_q4) continue;
    const std::int64_t dz = depth_mm_q4(g, std::min(left_q4, right_q4)) - depth_mm_q4(g, std::max(left_q4, right_q4));
    if (dz < p.side_depth_mm) continue;
    // Each part: its own columns, and the pixels there nearer its own mean than the other's (the
    // ramp the window smeared across the occlusion edge splits at its middle).
    const int tol_q4 = std::max(1, std::abs(right_q4 - left_q4) / 2);
    const int cut_u = r.min_u + best_k;
    const Region left = piece_stats(disparity_q4, r.min_u, cut_u - 1, r.min_v, r.max_v, left_q4 - tol_q4, left_q4 + tol_q4);
    const Region right = piece_stats(disparity_q4, cut_u, r.max_u, r.min_v, r.max_v, right_q4 - tol_q4, right_q4 + tol_q4);
    if (left.n_px < p.min_piece_px || right.n_px < p.min_piece_px) continue;
    regions[i] = left;
    regions[n++] = right;
  }
  return n;
}

}  // namespace hc::fw
