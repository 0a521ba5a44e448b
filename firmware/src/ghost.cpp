// firmware/src/ghost.cpp — the ghost tests of ghost.hpp (a learned shadow gone, a vacated place), on samples of a region's box.
#include "firmware/ghost.hpp"

#include <algorithm>
#include <cstdlib>

#include "firmware/bg_depth.hpp"

namespace hc::fw {

bool is_revealed_surface(ImageView<const std::uint8_t> frame, ImageView<const std::uint8_t> background,
                         ImageView<const std::uint16_t> disparity_q4, ImageView<const std::uint16_t> bg_disparity_q4,
                         const Region& r, const GhostParams& p) {
  if (!p.enabled || !frame.valid() || !background.valid() || !disparity_q4.valid() || !bg_disparity_q4.valid() ||
      r.disparity_q8 <= 0 || frame.channels != background.channels || frame.width != background.width ||
      frame.height != background.height)
    return false;
  const int ch = frame.channels;
  const int y0 = std::max<int>(0, r.min_v), y1 = std::min<int>(disparity_q4.height - 1, r.max_v);
  const int x0 = std::max<int>(0, r.min_u), x1 = std::min<int>(disparity_q4.width - 1, r.max_u);
  const std::int32_t d_q4 = (r.disparity_q8 + 8) / 16;
  std::int64_t sum_i[3] = {0, 0, 0}, sum_b[3] = {0, 0, 0};
  std::int64_t n = 0, n_known = 0, sum_d = 0, sum_bd = 0;
  // Sample steps: every pixel of a small box, a kGhostGrid x kGhostGrid grid of a large one.
  const int step_y = std::max(1, (y1 - y0 + kGhostGrid) / kGhostGrid), step_x = std::max(1, (x1 - x0 + kGhostGrid) / kGhostGrid);
  for (int y = y0; y <= y1; y += step_y) {
    const std::uint16_t* d = disparity_q4.row(y);
    const std::uint16_t* bd = bg_disparity_q4.row(y);
    const std::uint8_t* im = frame.row(y);
    const std::uint8_t* bg = background.row(y);
    for (int x = x0; x <= x1; x += step_x) {
      if (d[x] == 0 || std::abs(static_cast<std::int32_t>(d[x]) - d_q4) > p.tolerance_q4) continue;
      ++n;
      for (int c = 0; c < 3; ++c) {
        const int k = x * ch + (ch == 3 ? c : 0);
        sum_i[c] += im[k];
        sum_b[c] += bg[k];
      }
      if (bd[x] != 0) {
        ++n_known;
        sum_d += d[x];
        sum_bd += bd[x];
      }
    }
  }
  if (n == 0 || n_known * 100 < n * p.min_known_pct) return false;
  // On the surface: mean d <= mean bd * (1 + surface_pct / 100).
  if (sum_d * 100 > sum_bd * (100 + p.surface_pct)) return false;
  // Lit: min_gain <= sum I / sum B <= max_gain.
  const std::int64_t li = sum_i[0] + sum_i[1] + sum_i[2], lb = sum_b[0] + sum_b[1] + sum_b[2];
  if (lb <= 0 || li * 256 < lb * p.min_gain_q8 || li * 256 > lb * p.max_gain_q8) return false;
  if (ch != 3) return true;
  // Same chromaticity: 8 * 256 * sum_c |I_c lb - B_c li| / (li lb) <= max_chroma_q8.
  std::int64_t dev = 0;
  for (int c = 0; c < 3; ++c) dev += std::llabs(sum_i[c] * lb - sum_b[c] * li);
  // li * lb < (640*480*765)^2 ~ 5.6e16: dev * 2048 would overflow for huge regions, so compare in steps.
  return dev / li * 2048 / lb <= p.max_chroma_q8;
}

PixelBox vacated_window(const Region& r, int min_w_px, int min_h_px, int width, int height) {
  const int grow_x = std::max(0, min_w_px - (r.max_u - r.min_u + 1) + 1) / 2;
  const int grow_y = std::max(0, min_h_px - (r.max_v - r.min_v + 1) + 1) / 2;
  PixelBox b;
  b.x0 = std::max<int>(0, r.min_u - grow_x), b.x1 = std::min<int>(width - 1, r.max_u + grow_x);
  b.y0 = std::max<int>(0, r.min_v - grow_y), b.y1 = std::min<int>(height - 1, r.max_v + grow_y);
  return b;
}

bool is_vacated_place(ImageView<const std::uint16_t> disparity_q4, ImageView<const std::uint16_t> bg_disparity_q4,
                      ImageView<const std::uint8_t> drop_mask, const Region& r, int min_w_px, int min_h_px,
                      const GhostParams& p) {
  if (!p.enabled || p.vacated_max_kept_pct <= 0 || r.disparity_q8 < p.vacated_min_disparity_q4 * 16 ||
      !disparity_q4.valid() || !bg_disparity_q4.valid() || !drop_mask.valid() ||
      bg_disparity_q4.width != disparity_q4.width || bg_disparity_q4.height != disparity_q4.height ||
      drop_mask.width != disparity_q4.width || drop_mask.height != disparity_q4.height)
    return false;
  const PixelBox b = vacated_window(r, min_w_px, min_h_px, disparity_q4.width, disparity_q4.height);
  const int x0 = b.x0, y0 = b.y0, x1 = b.x1, y1 = b.y1;
  if (y0 > y1 || x0 > x1) return false;
  const int step_y = std::max(1, (y1 - y0 + kGhostGrid) / kGhostGrid), step_x = std::max(1, (x1 - x0 + kGhostGrid) / kGhostGrid);
  std::int32_t n_kept = 0, n_dropped = 0, n_behind = 0;
  for (int y = y0; y <= y1; y += step_y) {
    const std::uint16_t* d = disparity_q4.row(y);
    const std::uint16_t* bd = bg_disparity_q4.row(y);
    const std::uint8_t* m = drop_mask.row(y);
    for (int x = x0; x <= x1; x += step_x) {
      if (m[x] != kDepthKept) {
        ++n_dropped;
        n_behind += m[x] == kDepthBehind;
      } else if (d[x] != 0 && bd[x] != 0) {
        ++n_kept;  // judged against a background disparity and kept
      }
    }
  }
  const std::int32_t n = n_kept + n_dropped;
  if (n < kVacatedMinSamples) return false;
  return n_kept * 100 <= n * p.vacated_max_kept_pct && n_behind * 100 >= n * p.vacated_min_behind_pct;
}

void GhostPlaces::begin_frame() {
  for (Place& p : places_) p.seen = false;
}

bool GhostPlaces::confirm(const Region& r, int frames) {
  constexpr std::int32_t kMoveQ4 = kGhostMovePx * 16;
  Place* empty = nullptr;
  for (Place& p : places_) {
    if (p.frames == 0) {
      if (!empty) empty = &p;
      continue;
    }
    if (p.seen || std::abs(p.u_q4 - r.cog_u_q4) > kMoveQ4 || std::abs(p.v_q4 - r.cog_v_q4) > kMoveQ4) continue;
    p.seen = true;
    p.misses = 0;
    ++p.frames;
    if (follow_) p.u_q4 = r.cog_u_q4, p.v_q4 = r.cog_v_q4;
    return p.frames >= frames;
  }
  if (!empty) return false;
  *empty = Place{r.cog_u_q4, r.cog_v_q4, 1, 0, true};
  return frames <= 1;
}

void GhostPlaces::clear() {
  for (Place& p : places_) p = Place{};
}

void GhostPlaces::end_frame() {
  for (Place& p : places_)
    if (p.frames > 0 && !p.seen && ++p.misses > kGhostMaxMisses) p = Place{};
}

}  // namespace hc::fw
