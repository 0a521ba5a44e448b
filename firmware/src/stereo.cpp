// firmware/src/stereo.cpp — sparse-census block matcher, full-frame or restricted to foreground (subtraction stereo).
//
// Cost: a 16-bit sparse census over a 7x7 neighbourhood (offsets {-3,-1,1,3}^2), Hamming distance,
// summed over a (2r+1)^2 window. Column sums are kept per (x, d) and moved down one row at a time
// only where the row needs them (the foreground runs dilated by r); a column that was not needed in
// the row above is summed afresh. So the work grows with foreground pixels x disparities, and the
// full-frame mode (empty masks) is the same code with every pixel "foreground".
// Decision: winner-take-all, uniqueness against the best non-adjacent disparity, left-right check
// on the same aggregated costs (right pixel xr takes the best left pixel xr + d), parabola
// sub-pixel to 1/16 px. All integer; the inner loops over d are branch-free for auto-vectorising.
#pragma GCC optimize("O3")
#include <algorithm>
#include <cstring>
#include <memory>
#include <new>
#include <cstdlib>

#include "firmware/capacity.hpp"
#include "firmware/shadow.hpp"
#include "firmware/stereo.hpp"
#include "firmware/front_vec.hpp"

namespace hc::fw {

namespace {
constexpr int kCensusRadius = 3;               // sparse census over 7x7
constexpr int kMaxBlockRadius = 7;              // window at most 15x15: 225 x 16 < 65535
constexpr int kMergeGap = 16;                   // foreground runs this close are one span
constexpr std::int16_t kInvalidCost = 0x7FFF;   // aggregated cost of a disparity that is not a candidate

inline std::uint16_t popcount16(std::uint16_t v) {
  // Bit tricks rather than a popcnt instruction: the compiler vectorises these over d.
  std::uint32_t x = v;
  x = x - ((x >> 1) & 0x5555u);
  x = (x & 0x3333u) + ((x >> 2) & 0x3333u);
  x = (x + (x >> 4)) & 0x0F0Fu;
  return static_cast<std::uint16_t>((x + (x >> 8)) & 0x1Fu);
}
}  // namespace

struct StereoMatcher::State {
  int w = 0, h = 0, d = 0, r = 0;
  StereoParams p;
  int pad = 0;          // zero census columns left of x = 0 in the right image rows (x - d < 0)
  int cstride = 0;      // census row stride, elements
  std::unique_ptr<std::uint16_t[]> census_l, census_r;  // h rows of (pad + w)
  std::unique_ptr<std::int16_t[]> colsum;               // d rows of w: window column sums for the current row
  std::unique_ptr<int[]> colsum_row;                    // w: row the colsum of column x belongs to (-1 none)
  std::unique_ptr<std::int16_t[]> agg;                  // d rows of w: aggregated costs, kInvalidCost = no candidate
  std::unique_ptr<std::uint8_t[]> need;                 // w: column needed this row (fg dilated by r)
  std::unique_ptr<std::int16_t[]> row_lo, row_hi;       // h: x extent of left foreground per row
  std::unique_ptr<std::int16_t[]> best_c, best_d, second_c;  // w: WTA of the current row
  std::unique_ptr<std::int16_t[]> rbest_c, rbest_d;     // w + d: right-to-left WTA, indexed xr + d
  std::unique_ptr<std::int16_t[]> runs;                 // w + 2: [start, end] pairs of the row's fg runs

  std::uint16_t* cl(int y) { return census_l.get() + static_cast<std::ptrdiff_t>(y) * cstride + pad; }
  std::uint16_t* cr(int y) { return census_r.get() + static_cast<std::ptrdiff_t>(y) * cstride + pad; }
  std::int16_t* col(int d) { return colsum.get() + static_cast<std::ptrdiff_t>(d) * w; }
  std::int16_t* ag(int d) { return agg.get() + static_cast<std::ptrdiff_t>(d) * w; }
};

StereoMatcher::StereoMatcher() = default;
StereoMatcher::~StereoMatcher() = default;
StereoMatcher::StereoMatcher(StereoMatcher&&) noexcept = default;
StereoMatcher& StereoMatcher::operator=(StereoMatcher&&) noexcept = default;

bool StereoMatcher::init(int width, int height, const StereoParams& p) {
  if (width <= 0 || height <= 0 || width > hc::cap::kMaxWidth || height > hc::cap::kMaxHeight) return false;
  if (p.max_disparity < 1 || p.max_disparity > hc::cap::kMaxDisparity) return false;
  if (p.block_radius < 0 || p.block_radius > kMaxBlockRadius) return false;
  if (p.uniqueness_pct < 0 || p.uniqueness_pct > 100 || p.lr_tolerance_px < 0) return false;
  auto s = std::unique_ptr<State>(new (std::nothrow) State);
  if (!s) return false;
  s->w = width;
  s->h = height;
  s->d = p.max_disparity;
  s->r = p.block_radius;
  s->p = p;
  s->pad = (p.max_disparity + kMaxBlockRadius + 7) & ~7;
  s->cstride = s->pad + width;
  const std::size_t wd = static_cast<std::size_t>(width) * p.max_disparity;
  const std::size_t cn = static_cast<std::size_t>(height) * s->cstride;
  const std::size_t wpd = static_cast<std::size_t>(width) + p.max_disparity;
  s->census_l.reset(new (std::nothrow) std::uint16_t[cn]());
  s->census_r.reset(new (std::nothrow) std::uint16_t[cn]());
  s->colsum.reset(new (std::nothrow) std::int16_t[wd]());
  s->colsum_row.reset(new (std::nothrow) int[width]);
  s->agg.reset(new (std::nothrow) std::int16_t[wd]());
  s->need.reset(new (std::nothrow) std::uint8_t[width]());
  s->row_lo.reset(new (std::nothrow) std::int16_t[height]);
  s->row_hi.reset(new (std::nothrow) std::int16_t[height]);
  s->best_c.reset(new (std::nothrow) std::int16_t[width]);
  s->best_d.reset(new (std::nothrow) std::int16_t[width]);
  s->second_c.reset(new (std::nothrow) std::int16_t[width]);
  s->rbest_c.reset(new (std::nothrow) std::int16_t[wpd]);
  s->rbest_d.reset(new (std::nothrow) std::int16_t[wpd]);
  s->runs.reset(new (std::nothrow) std::int16_t[static_cast<std::size_t>(width) + 2]);
  if (!s->census_l || !s->census_r || !s->colsum || !s->colsum_row || !s->agg || !s->need || !s->row_lo ||
      !s->row_hi || !s->best_c || !s->best_d || !s->second_c || !s->rbest_c || !s->rbest_d || !s->runs)
    return false;
  s_ = std::move(s);
  return true;
}

namespace {

// Census of grey row y over columns [x0, x1] into out[x]. Neighbours outside the image are clamped.
void census_row(ImageView<const std::uint8_t> g, int y, int x0, int x1, std::uint16_t* __restrict out) {
  const int w = g.width, h = g.height;
  const std::uint8_t* rows[4];
  static constexpr int kOff[4] = {-3, -1, 1, 3};
  for (int i = 0; i < 4; ++i) rows[i] = g.row(std::clamp(y + kOff[i], 0, h - 1));
  const std::uint8_t* c = g.row(y);
  const int ix0 = std::max(x0, kCensusRadius), ix1 = std::min(x1, w - 1 - kCensusRadius);
  for (int x = ix0; x <= ix1; ++x) out[x] = 0;
  int bit = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint8_t* __restrict rr = rows[i];
    for (int j = 0; j < 4; ++j, ++bit) {
      const std::uint8_t* __restrict rs = rr + kOff[j];
      for (int x = ix0; x <= ix1; ++x)
        out[x] = static_cast<std::uint16_t>(out[x] | (static_cast<std::uint16_t>(rs[x] < c[x]) << bit));
    }
  }
  // Border columns (clamped neighbours).
  for (int x = x0; x <= x1; ++x) {
    if (x >= ix0 && x <= ix1) continue;
    std::uint16_t v = 0;
    int b = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j, ++b)
        v = static_cast<std::uint16_t>(v | (static_cast<std::uint16_t>(rows[i][std::clamp(x + kOff[j], 0, w - 1)] < c[x]) << b));
    out[x] = v;
  }
}

// col[x] += H(a_l[x], a_r[x]) - H(b_l[x], b_r[x]) over [x0, x1] (a row enters the window, b leaves).
HC_VEC void slide_columns(std::int16_t* __restrict col, const std::uint16_t* __restrict al, const std::uint16_t* __restrict ar,
                   const std::uint16_t* __restrict bl, const std::uint16_t* __restrict br, int x0, int x1) {
  for (int x = x0; x <= x1; ++x)
    col[x] = static_cast<std::int16_t>(col[x] + popcount16(static_cast<std::uint16_t>(al[x] ^ ar[x])) -
                                       popcount16(static_cast<std::uint16_t>(bl[x] ^ br[x])));
}

// a[i] = sum of c[i .. i + 2r] (the caller passes c offset by -r), vectorised over i.
HC_VEC void box_sum(const std::int16_t* __restrict c, std::int16_t* __restrict a, int r2, int n) {
  for (int i = 0; i < n; ++i) a[i] = c[i];
  for (int k = 1; k <= r2; ++k) {
    const std::int16_t* __restrict ck = c + k;
    for (int i = 0; i < n; ++i) a[i] = static_cast<std::int16_t>(a[i] + ck[i]);
  }
}

// a[i] = kInvalidCost where m[i] is not foreground.
HC_VEC void keep_where_fg(std::int16_t* __restrict a, const std::uint8_t* __restrict m, int n) {
  for (int i = 0; i < n; ++i) a[i] = m[i] == kLabelForeground ? a[i] : kInvalidCost;
}

HC_VEC void wta_update(const std::int16_t* __restrict a, std::int16_t* __restrict bc, std::int16_t* __restrict bd,
                       std::int16_t d, int n) {
  for (int i = 0; i < n; ++i) {
    const std::int16_t v = a[i];
    const bool m = v < bc[i];
    bc[i] = m ? v : bc[i];
    bd[i] = m ? d : bd[i];
  }
}

// Best cost over disparities more than one away from the winner.
HC_VEC void second_update(const std::int16_t* __restrict a, const std::int16_t* __restrict bd, std::int16_t* __restrict sc,
                          std::int16_t d, int n) {
  for (int i = 0; i < n; ++i) {
    const std::uint16_t off = static_cast<std::uint16_t>(d - bd[i] + 1);
    const std::int16_t v = (off > 2) ? a[i] : kInvalidCost;
    sc[i] = v < sc[i] ? v : sc[i];
  }
}

HC_VEC void add_columns(std::int16_t* __restrict col, const std::uint16_t* __restrict l, const std::uint16_t* __restrict r,
                 int x0, int x1) {
  for (int x = x0; x <= x1; ++x)
    col[x] = static_cast<std::int16_t>(col[x] + popcount16(static_cast<std::uint16_t>(l[x] ^ r[x])));
}

}  // namespace

void StereoMatcher::compute(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                            ImageView<const std::uint8_t> left_mask, ImageView<const std::uint8_t> right_mask,
                            ImageView<std::uint16_t> disparity_q4) {
  State& s = *s_;
  const int w = s.w, h = s.h, nd = s.d, r = s.r;
  if (!disparity_q4.valid() || disparity_q4.width != w || disparity_q4.height != h) return;
  for (int y = 0; y < h; ++y) std::memset(disparity_q4.row(y), 0, static_cast<std::size_t>(w) * sizeof(std::uint16_t));
  if (!left.valid() || !right.valid() || left.width != w || left.height != h || right.width != w || right.height != h ||
      left.channels != 1 || right.channels != 1)
    return;
  const bool masked_l = left_mask.data != nullptr;
  const bool masked_r = right_mask.data != nullptr;
  if ((masked_l && (left_mask.width != w || left_mask.height != h)) ||
      (masked_r && (right_mask.width != w || right_mask.height != h)))
    return;

  // 1. Foreground extent per row of the left image, restricted to matchable pixels.
  const int xmin_match = r, xmax_match = w - 1 - r;
  int ymin = h, ymax = -1;
  for (int y = 0; y < h; ++y) {
    int lo = w, hi = -1;
    if (y >= r && y < h - r) {
      if (!masked_l) {
        lo = xmin_match;
        hi = xmax_match;
      } else {
        const std::uint8_t* m = left_mask.row(y);
        for (int x = xmin_match; x <= xmax_match; ++x)
          if (m[x] == kLabelForeground) {
            lo = x;
            break;
          }
        for (int x = xmax_match; x >= lo; --x)
          if (m[x] == kLabelForeground) {
            hi = x;
            break;
          }
      }
    }
    s.row_lo[y] = static_cast<std::int16_t>(lo);
    s.row_hi[y] = static_cast<std::int16_t>(hi);
    if (hi >= lo) {
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
    }
  }
  if (ymax < 0) return;

  // 2. Census where windows will read it: rows y +- r, columns of the extent +- r (right: - d too).
  for (int y = std::max(0, ymin - r); y <= std::min(h - 1, ymax + r); ++y) {
    int lo = w, hi = -1;
    for (int yy = std::max(ymin, y - r); yy <= std::min(ymax, y + r); ++yy) {
      if (s.row_hi[yy] < s.row_lo[yy]) continue;
      lo = std::min<int>(lo, s.row_lo[yy]);
      hi = std::max<int>(hi, s.row_hi[yy]);
    }
    if (hi < lo) continue;
    census_row(left, y, std::max(0, lo - r), std::min(w - 1, hi + r), s.cl(y));
    census_row(right, y, std::max(0, lo - r - nd + 1), std::min(w - 1, hi + r), s.cr(y));
  }

  std::fill(s.colsum_row.get(), s.colsum_row.get() + w, -1);
  const int uniq = s.p.uniqueness_pct;
  const int lr_tol = s.p.lr_tolerance_px;
  std::uint8_t* need = s.need.get();
  std::int16_t* runs = s.runs.get();
  std::int16_t* bc = s.best_c.get();
  std::int16_t* bd = s.best_d.get();
  std::int16_t* sc = s.second_c.get();
  std::int16_t* rc = s.rbest_c.get() + nd;  // indexed by xr >= -nd
  std::int16_t* rd = s.rbest_d.get() + nd;

  for (int y = ymin; y <= ymax; ++y) {
    const int lo = s.row_lo[y], hi = s.row_hi[y];
    if (hi < lo) continue;
    const std::uint8_t* lm = masked_l ? left_mask.row(y) : nullptr;
    const std::uint8_t* rm = masked_r ? right_mask.row(y) : nullptr;

    // 3. Foreground spans of the row (at most w/2 + 1 of them: the runs array holds w + 2 entries).
    int n_runs = 0;
    if (lm == nullptr) {
      runs[0] = static_cast<std::int16_t>(lo);
      runs[1] = static_cast<std::int16_t>(hi);
      n_runs = 1;
    } else {
      for (int x = lo; x <= hi;) {
        while (x <= hi && lm[x] != kLabelForeground) ++x;
        if (x > hi) break;
        const int x0 = x;
        while (x <= hi && lm[x] == kLabelForeground) ++x;
        // Runs closer than kMergeGap are processed as one span (gap pixels are costed, then marked
        // invalid): fewer, longer vector loops. A chessboard row is a single span.
        if (n_runs > 0 && x0 - runs[2 * n_runs - 1] <= kMergeGap) {
          runs[2 * n_runs - 1] = static_cast<std::int16_t>(x - 1);
        } else {
          runs[2 * n_runs] = static_cast<std::int16_t>(x0);
          runs[2 * n_runs + 1] = static_cast<std::int16_t>(x - 1);
          ++n_runs;
        }
      }
    }

    // 4. Columns needed (runs dilated by r); column sums moved down from y-1 where valid, else afresh.
    const int nlo = std::max(0, lo - r), nhi = std::min(w - 1, hi + r);
    std::memset(need + nlo, 0, static_cast<std::size_t>(nhi - nlo + 1));
    for (int k = 0; k < n_runs; ++k)
      std::memset(need + (runs[2 * k] - r), 1, static_cast<std::size_t>(runs[2 * k + 1] - runs[2 * k] + 2 * r + 1));
    for (int x = nlo; x <= nhi;) {
      if (!need[x]) {
        ++x;
        continue;
      }
      const bool inc = s.colsum_row[x] == y - 1;
      const int a = x;
      while (x <= nhi && need[x] && (s.colsum_row[x] == y - 1) == inc) ++x;
      const int b = x - 1;
      if (inc) {
        const std::uint16_t *al = s.cl(y + r), *ar = s.cr(y + r), *bl = s.cl(y - r - 1), *br = s.cr(y - r - 1);
        for (int d = 0; d < nd; ++d) slide_columns(s.col(d), al, ar - d, bl, br - d, a, b);
      } else {
        for (int d = 0; d < nd; ++d) {
          std::int16_t* col = s.col(d);
          std::memset(col + a, 0, static_cast<std::size_t>(b - a + 1) * sizeof(std::int16_t));
          for (int yy = y - r; yy <= y + r; ++yy) add_columns(col, s.cl(yy), s.cr(yy) - d, a, b);
        }
      }
      for (int i = a; i <= b; ++i) s.colsum_row[i] = y;
    }

    // 5. Aggregated costs of the foreground pixels (only read within the runs).
    for (int k = 0; k < n_runs; ++k) {
      const int x0 = runs[2 * k], x1 = runs[2 * k + 1];
      for (int d = 0; d < nd; ++d) {
        std::int16_t* __restrict a = s.ag(d);
        const std::int16_t* __restrict c = s.col(d);
        // Candidates need the right window inside the image (x - d - r >= 0) and a foreground right pixel.
        const int xv = std::clamp(d + r, x0, x1 + 1);
        for (int x = x0; x < xv; ++x) a[x] = kInvalidCost;
        if (xv <= x1) box_sum(c + xv - r, a + xv, 2 * r, x1 - xv + 1);
        if (rm != nullptr && xv <= x1) keep_where_fg(a + xv, rm - d + xv, x1 - xv + 1);
        if (lm != nullptr && xv <= x1) keep_where_fg(a + xv, lm + xv, x1 - xv + 1);
      }
      // 6. Winner-take-all and the best non-adjacent cost, vectorised over x.
      for (int x = x0; x <= x1; ++x) {
        bc[x] = kInvalidCost;
        bd[x] = -1;
        sc[x] = kInvalidCost;
      }
      for (int d = 0; d < nd; ++d) wta_update(s.ag(d) + x0, bc + x0, bd + x0, static_cast<std::int16_t>(d), x1 - x0 + 1);
      for (int d = 0; d < nd; ++d) second_update(s.ag(d) + x0, bd + x0, sc + x0, static_cast<std::int16_t>(d), x1 - x0 + 1);
    }

    // 7. Right-to-left winner of every right pixel a foreground pixel can reach (xr = x - d), over
    //    the foreground left pixels xr + d of all runs.
    for (int k = 0; k < n_runs; ++k)
      for (int xr = runs[2 * k] - nd + 1; xr <= runs[2 * k + 1]; ++xr) {
        rc[xr] = kInvalidCost;
        rd[xr] = -1;
      }
    for (int k = 0; k < n_runs; ++k) {
      const int x0 = runs[2 * k], n = runs[2 * k + 1] - x0 + 1;
      for (int d = 0; d < nd; ++d)
        wta_update(s.ag(d) + x0, rc + x0 - d, rd + x0 - d, static_cast<std::int16_t>(d), n);
    }

    // 8. Uniqueness, left-right check, sub-pixel.
    std::uint16_t* out = disparity_q4.row(y);
    for (int k = 0; k < n_runs; ++k) {
      for (int x = runs[2 * k]; x <= runs[2 * k + 1]; ++x) {
        const int best = bd[x];
        if (best < 0 || bc[x] == kInvalidCost) continue;  // also every non-foreground pixel of a span
        const int c0 = bc[x];
        if (sc[x] != kInvalidCost && (sc[x] - c0) * 100 <= uniq * c0) continue;
        if (std::abs(rd[x - best] - best) > lr_tol) continue;
        int q4 = best * 16;
        if (best > 0 && best < nd - 1) {
          const int cm = s.ag(best - 1)[x], cp = s.ag(best + 1)[x];
          if (cm != kInvalidCost && cp != kInvalidCost) {
            const int den = cm - 2 * c0 + cp;
            const int num = 8 * (cm - cp);
            if (den > 0) q4 += std::clamp((num + (num >= 0 ? den / 2 : -den / 2)) / den, -8, 8);
          }
        }
        out[x] = static_cast<std::uint16_t>(best == 0 ? 0 : std::max(q4, 1));
      }
    }
  }
}

}  // namespace hc::fw
