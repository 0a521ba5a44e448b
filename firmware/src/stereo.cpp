// firmware/src/stereo.cpp — sparse-census block matcher, full-frame or restricted to foreground (subtraction stereo).
//
// Cost: a 16-bit sparse census over a 7x7 neighbourhood (offsets {-3,-1,1,3}^2), Hamming distance,
// summed over a (2r+1)^2 window. Disparities are processed per pixel in blocks of 16 lanes
// (stereo_kernels.cpp), every array is laid out [x][d] so that a pixel's costs are contiguous:
//  - the Hamming costs of a row are computed once into a ring of 2r+2 rows (census XOR popcount),
//    only at the columns some row within r needs (its foreground spans dilated by r);
//  - the window column sums move down one row (+ entering row - leaving row of the ring) where the
//    row above had them, and are summed afresh from the ring elsewhere;
//  - along a foreground span the window sum slides in x (+ column x+r - column x-r-1), and winner,
//    second best, sub-pixel and the right image's winner (a sliding register window over x - d)
//    come out of the same pass over the pixel's disparities.
// So the work grows with foreground pixels x disparities, and the full-frame mode (empty masks) is
// the same code with every pixel "foreground".
// Decision: winner-take-all, uniqueness against the best non-adjacent disparity, left-right check
// on the same aggregated costs (right pixel xr takes the best left pixel xr + d), parabola
// sub-pixel to 1/16 px. All integer. Ties go to the smaller disparity everywhere.
#pragma GCC optimize("O3")
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>

#include "firmware/capacity.hpp"
#include "firmware/front_vec.hpp"
#include "firmware/mask_scan.hpp"
#include "firmware/shadow.hpp"
#include "firmware/stereo.hpp"
#include "firmware/stereo_kernels.hpp"

namespace hc::fw {

namespace {
constexpr int kCensusRadius = 3;               // sparse census over 7x7
constexpr int kMaxBlockRadius = 7;              // window at most 15x15: 225 x 16 < 0x7FFF
constexpr int kMergeGap = 4;                    // foreground runs this close are one span (slide through the gap)
constexpr int kWordBits = 64;                   // column masks: one bit per column
}  // namespace

struct StereoMatcher::State {
  int w = 0, h = 0, d = 0, r = 0;
  int dp = 0;           // disparities rounded up to whole blocks of kLanes
  int nb = 0;           // blocks per pixel
  int nw = 0;           // 64-bit words per column-mask row
  int rstride = 0;      // reversed right census row: w + dp elements
  StereoParams p;
  bool ham_v4 = false;  // 512-bit Hamming kernel: the CPU has it (x86-64-v4) and nb is even
  bool ham_bitalg = false;  // ... with the CPU's 16-bit popcount (AVX512-BITALG), any nb
  bool lr_v4 = false;       // left-right check with 512-bit permutes (x86-64-v4)
  std::unique_ptr<std::uint16_t[]> census_l;   // h rows of w
  std::unique_ptr<std::uint16_t[]> census_rr;  // h rows of (w + dp): right census reversed, [w - 1 - xr]; 0 for xr < 0
  std::unique_ptr<std::uint16_t[]> census_tmp; // w: one right row before reversing
  std::unique_ptr<std::uint8_t[]> hring;       // (2r + 2) rows of w * dp: Hamming costs (<= 16), [x * dp + d]
  std::unique_ptr<std::int16_t[]> colsum;      // w * dp: window column sums of the current row
  std::unique_ptr<int[]> colsum_row;           // w: row the column sum of x belongs to (-2 none)
  std::unique_ptr<std::uint64_t[]> fgbits;     // h rows of nw: the row's matchable left foreground
  std::unique_ptr<std::uint64_t[]> need;       // h rows of nw: columns the row's windows read
  std::unique_ptr<std::uint64_t[]> vneed;      // h rows of nw: columns some row within r needs
  std::unique_ptr<std::int16_t[]> row_lo, row_hi;  // h: x extent of left foreground per row
  std::unique_ptr<std::int16_t[]> rinv;        // w + dp: kInvalidCost where right pixel xr cannot match, [w - 1 - xr]
  std::unique_ptr<std::int16_t[]> dinv;        // dp: kInvalidCost for padding lanes d >= max_disparity
  std::unique_ptr<std::int16_t[]> rbest_c, rbest_d;  // w + dp: right-to-left winner, [w - 1 - xr]
  std::unique_ptr<std::uint16_t[]> rbest_key;   // w + dp: the same as keys (at most 64 disparities)
  std::uint16_t reject_key[kKeyCostCap + 1] = {};  // uniqueness test on keys (SpanArgs::reject_key)
  std::unique_ptr<std::int16_t[]> best_d;      // w: winner of the row's pixels, -1 none / rejected
  std::unique_ptr<std::int16_t[]> runs;        // h rows of runs_stride: [start, end] pairs of each row's spans (step 1)
  std::unique_ptr<std::int16_t[]> n_runs;      // h: spans per row
  int runs_stride = 0;                         // 2 x the most spans a row can have
  std::int16_t* runs_row(int y) { return runs.get() + static_cast<std::ptrdiff_t>(y) * runs_stride; }

  std::uint16_t* cl(int y) { return census_l.get() + static_cast<std::ptrdiff_t>(y) * w; }
  std::uint16_t* crr(int y) { return census_rr.get() + static_cast<std::ptrdiff_t>(y) * rstride; }
  std::uint8_t* hrow(int y) { return hring.get() + static_cast<std::ptrdiff_t>(y % (2 * r + 2)) * w * dp; }
  std::uint64_t* fg_row(int y) { return fgbits.get() + static_cast<std::ptrdiff_t>(y) * nw; }
  std::uint64_t* need_row(int y) { return need.get() + static_cast<std::ptrdiff_t>(y) * nw; }
  std::uint64_t* vneed_row(int y) { return vneed.get() + static_cast<std::ptrdiff_t>(y) * nw; }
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
  s->dp = (p.max_disparity + kLanes - 1) / kLanes * kLanes;
  s->nb = s->dp / kLanes;
  s->nw = (width + kWordBits - 1) / kWordBits;
  s->rstride = width + s->dp;
  s->ham_v4 = hc_cpu_has_v4() && s->nb % 2 == 0;
  s->ham_bitalg = hc_cpu_has_bitalg();
  s->lr_v4 = hc_cpu_has_v4();
  const std::size_t wd = static_cast<std::size_t>(width) * s->dp;
  const std::size_t wpd = static_cast<std::size_t>(width) + s->dp;
  const std::size_t masks = static_cast<std::size_t>(height) * s->nw;
  s->census_l.reset(new (std::nothrow) std::uint16_t[static_cast<std::size_t>(height) * width]());
  s->census_rr.reset(new (std::nothrow) std::uint16_t[static_cast<std::size_t>(height) * s->rstride]());
  s->census_tmp.reset(new (std::nothrow) std::uint16_t[width]());
  s->hring.reset(new (std::nothrow) std::uint8_t[wd * (2 * s->r + 2)]());
  s->colsum.reset(new (std::nothrow) std::int16_t[wd]());
  s->colsum_row.reset(new (std::nothrow) int[width]);
  s->fgbits.reset(new (std::nothrow) std::uint64_t[masks]());
  s->need.reset(new (std::nothrow) std::uint64_t[masks]());
  s->vneed.reset(new (std::nothrow) std::uint64_t[masks]());
  s->row_lo.reset(new (std::nothrow) std::int16_t[height]);
  s->row_hi.reset(new (std::nothrow) std::int16_t[height]);
  s->rinv.reset(new (std::nothrow) std::int16_t[wpd]);
  s->dinv.reset(new (std::nothrow) std::int16_t[s->dp]);
  s->rbest_c.reset(new (std::nothrow) std::int16_t[wpd]);
  s->rbest_d.reset(new (std::nothrow) std::int16_t[wpd]);
  s->rbest_key.reset(new (std::nothrow) std::uint16_t[wpd]);
  s->best_d.reset(new (std::nothrow) std::int16_t[width]());
  // Spans are more than kMergeGap apart, so a row has at most (w + kMergeGap) / (kMergeGap + 1) + 1.
  s->runs_stride = 2 * ((width + kMergeGap) / (kMergeGap + 1) + 1);
  s->runs.reset(new (std::nothrow) std::int16_t[static_cast<std::size_t>(height) * s->runs_stride]);
  s->n_runs.reset(new (std::nothrow) std::int16_t[height]);
  if (!s->census_l || !s->census_rr || !s->census_tmp || !s->hring || !s->colsum || !s->colsum_row || !s->fgbits ||
      !s->need || !s->vneed || !s->row_lo || !s->row_hi || !s->rinv || !s->dinv || !s->rbest_c || !s->rbest_d ||
      !s->rbest_key || !s->best_d || !s->runs || !s->n_runs)
    return false;
  for (int d = 0; d < s->dp; ++d) s->dinv[d] = d < p.max_disparity ? 0 : kInvalidCost;
  make_reject_keys(p.uniqueness_pct, s->reject_key);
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
  const std::uint8_t* __restrict c = g.row(y);
  const std::uint8_t* __restrict r0 = rows[0];
  const std::uint8_t* __restrict r1 = rows[1];
  const std::uint8_t* __restrict r2 = rows[2];
  const std::uint8_t* __restrict r3 = rows[3];
  const int ix0 = std::max(x0, kCensusRadius), ix1 = std::min(x1, w - 1 - kCensusRadius);
  // One pass, all 16 comparisons per pixel (bit 4 i + j: row offset i, column offset j); 32 pixels
  // per step in byte lanes (census_span), the rest here.
  const auto row4 = [c](const std::uint8_t* __restrict rr, int x, int shift) {
    return static_cast<std::uint16_t>(((rr[x - 3] < c[x]) | (rr[x - 1] < c[x]) << 1 | (rr[x + 1] < c[x]) << 2 |
                                       (rr[x + 3] < c[x]) << 3)
                                      << shift);
  };
  int done = ix1 >= ix0 ? census_span(r0, r1, r2, r3, c, ix0, ix1 - ix0 + 1, out) : 0;
  // The rest as one more block of 32 ending at ix1 when that block lies inside the image's interior:
  // it recomputes (identical) census values left of ix0 + done, possibly left of x0 too, which only
  // writes correct census values to columns nobody asked for.
  if (ix0 + done <= ix1 && ix1 - 31 >= kCensusRadius) {
    census_span(r0, r1, r2, r3, c, ix1 - 31, 32, out);
    done = ix1 - ix0 + 1;
  }
  for (int x = ix0 + done; x <= ix1; ++x)
    out[x] = static_cast<std::uint16_t>(row4(r0, x, 0) | row4(r1, x, 4) | row4(r2, x, 8) | row4(r3, x, 12));
  // Border columns (clamped neighbours): those of [x0, x1] left of ix0 and right of ix1.
  const auto border = [&](int x) {
    std::uint16_t v = 0;
    int b = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j, ++b)
        v = static_cast<std::uint16_t>(v | (static_cast<std::uint16_t>(rows[i][std::clamp(x + kOff[j], 0, w - 1)] < c[x]) << b));
    out[x] = v;
  };
  const int left_end = std::min(x1, ix0 - 1);
  for (int x = x0; x <= left_end; ++x) border(x);
  for (int x = std::max({x0, ix1 + 1, left_end + 1}); x <= x1; ++x) border(x);
}

// Bits [a, b] of a column mask.
void set_bits(std::uint64_t* m, int a, int b) {
  for (int wi = a / kWordBits; wi <= b / kWordBits; ++wi) {
    const int lo = std::max(a, wi * kWordBits) - wi * kWordBits, hi = std::min(b, wi * kWordBits + kWordBits - 1) - wi * kWordBits;
    const std::uint64_t bits = (hi == kWordBits - 1 ? ~std::uint64_t{0} : ((std::uint64_t{1} << (hi + 1)) - 1)) &
                               ~((std::uint64_t{1} << lo) - 1);
    m[wi] |= bits;
  }
}

// Calls f(a, b) for each run [a, b] of set bits of a column mask, left to right.
template <typename F>
void for_each_run(const std::uint64_t* m, int nw, F&& f) {
  int x = 0;
  const int n = nw * kWordBits;
  while (x < n) {
    int wi = x / kWordBits;
    std::uint64_t v = m[wi] & (~std::uint64_t{0} << (x % kWordBits));
    while (v == 0 && ++wi < nw) v = m[wi];
    if (v == 0) return;
    const int a = wi * kWordBits + __builtin_ctzll(v);
    // End of the run: first clear bit at or after a.
    int wj = a / kWordBits;
    std::uint64_t u = ~m[wj] & (~std::uint64_t{0} << (a % kWordBits));
    while (u == 0 && ++wj < nw) u = ~m[wj];
    const int e = u == 0 ? n : wj * kWordBits + __builtin_ctzll(u);
    f(a, e - 1);
    x = e;
  }
}

// Column mask of the left foreground within [lo, hi] (all of it without a mask), eight labels per step.
void foreground_mask(const std::uint8_t* lm, int lo, int hi, std::uint64_t* bits, int nw) {
  std::memset(bits, 0, static_cast<std::size_t>(nw) * sizeof(std::uint64_t));
  if (lm == nullptr) {
    set_bits(bits, lo, hi);
    return;
  }
  int x = lo;
  for (; x + 8 <= hi + 1; x += 8) {
    const std::uint64_t b = foreground_bits8(load_word(lm + x));
    if (b == 0) continue;
    const int off = x % kWordBits;
    bits[x / kWordBits] |= b << off;
    if (off > kWordBits - 8) bits[x / kWordBits + 1] |= b >> (kWordBits - off);
  }
  for (; x <= hi; ++x)
    if (lm[x] == kLabelForeground) bits[x / kWordBits] |= std::uint64_t{1} << (x % kWordBits);
}

// Foreground runs of a column mask; runs closer than kMergeGap are one span (the gap is slid through).
int find_spans(const std::uint64_t* bits, int nw, std::int16_t* runs) {
  int n_runs = 0;
  for_each_run(bits, nw, [&](int a, int b) {
    if (n_runs > 0 && a - runs[2 * n_runs - 1] <= kMergeGap) {
      runs[2 * n_runs - 1] = static_cast<std::int16_t>(b);
    } else {
      runs[2 * n_runs] = static_cast<std::int16_t>(a);
      runs[2 * n_runs + 1] = static_cast<std::int16_t>(b);
      ++n_runs;
    }
  });
  return n_runs;
}

}  // namespace

void StereoMatcher::compute(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                            ImageView<const std::uint8_t> left_mask, ImageView<const std::uint8_t> right_mask,
                            ImageView<std::uint16_t> disparity_q4) {
  State& s = *s_;
  const int w = s.w, h = s.h, nd = s.d, r = s.r, dp = s.dp, nw = s.nw;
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

  // 1. Foreground extent per row of the left image, restricted to matchable pixels; the spans of
  //    each row dilated by r are the columns its windows read (need).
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
        lo = first_foreground(m, xmin_match, xmax_match);
        hi = lo > xmax_match ? -1 : last_foreground(m, lo, xmax_match);
        if (hi < 0) lo = w;
      }
    }
    s.row_lo[y] = static_cast<std::int16_t>(lo);
    s.row_hi[y] = static_cast<std::int16_t>(hi);
    if (hi >= lo) {
      if (ymax < 0) ymin = y;
      ymax = y;
      std::uint64_t* nrow = s.need_row(y);
      std::memset(nrow, 0, static_cast<std::size_t>(nw) * sizeof(std::uint64_t));
      std::uint64_t* frow = s.fg_row(y);
      foreground_mask(masked_l ? left_mask.row(y) : nullptr, lo, hi, frow, nw);
      std::int16_t* runs = s.runs_row(y);
      const int n_runs = find_spans(frow, nw, runs);
      s.n_runs[y] = static_cast<std::int16_t>(n_runs);
      for (int k = 0; k < n_runs; ++k) set_bits(nrow, runs[2 * k] - r, runs[2 * k + 1] + r);
    }
  }
  if (ymax < 0) return;

  // 2. Columns each row's Hamming costs are needed at (any row within r needs them), and the census
  //    there: left at those columns, right also up to dp - 1 columns further left.
  const int y_first = ymin - r, y_last = ymax + r;
  for (int yy = y_first; yy <= y_last; ++yy) {
    std::uint64_t* v = s.vneed_row(yy);
    std::memset(v, 0, static_cast<std::size_t>(nw) * sizeof(std::uint64_t));
    for (int y = std::max(ymin, yy - r); y <= std::min(ymax, yy + r); ++y) {
      if (s.row_hi[y] < s.row_lo[y]) continue;
      const std::uint64_t* n = s.need_row(y);
      for (int wi = 0; wi < nw; ++wi) v[wi] |= n[wi];
    }
    // Right: the runs extended dp - 1 to the left, overlapping ones merged.
    std::uint16_t* tmp = s.census_tmp.get();
    std::uint16_t* rr = s.crr(yy) + (w - 1);
    int ra = 0, rb = -1;
    const auto right_census = [&]() {
      if (rb < ra) return;
      census_row(right, yy, ra, rb, tmp);
      reverse_copy(tmp + ra, rr - ra, rb - ra + 1);
    };
    for_each_run(v, nw, [&](int a, int b) {
      census_row(left, yy, a, b, s.cl(yy));
      const int a2 = std::max(0, a - dp + 1);
      if (rb >= ra && a2 <= rb + 1) {
        rb = b;
      } else {
        right_census();
        ra = a2;
        rb = b;
      }
    });
    right_census();
  }

  const auto hamming = [&](int yy) {
    std::uint8_t* out = s.hrow(yy);
    const std::uint16_t* cl = s.cl(yy);
    const std::uint16_t* rr = s.crr(yy) + (w - 1);
    if (s.ham_bitalg)
      for_each_run(s.vneed_row(yy), nw, [&](int a, int b) { hamming_cols_bitalg(cl, rr, out, a, b, s.nb); });
    else if (s.ham_v4)
      for_each_run(s.vneed_row(yy), nw, [&](int a, int b) { hamming_cols_v4(cl, rr, out, a, b, s.nb); });
    else
      for_each_run(s.vneed_row(yy), nw, [&](int a, int b) { hamming_cols(cl, rr, out, a, b, s.nb); });
  };
  for (int yy = y_first; yy < ymin + r; ++yy) hamming(yy);

  // No column sum is valid yet: the marker must differ from every y - 1 >= -1 (r = 0 starts at y = 0).
  std::fill(s.colsum_row.get(), s.colsum_row.get() + w, -2);
  std::int16_t* bd = s.best_d.get();
  std::int16_t* rinv = s.rinv.get() + (w - 1);  // rinv[-xr]
  std::int16_t* rc = s.rbest_c.get() + (w - 1);
  std::int16_t* rd = s.rbest_d.get() + (w - 1);
  std::uint16_t* rk = s.rbest_key.get() + (w - 1);
  const bool keys = uses_keys(s.nb);
  const std::uint8_t* hrows[2 * kMaxBlockRadius + 1];

  SpanArgs a;
  a.col = s.colsum.get();
  a.rinv = rinv;
  a.dinv_last = s.dinv.get() + dp - kLanes;
  a.rc = rc;
  a.rd = rd;
  a.rk = rk;
  a.bd = bd;
  a.dp = dp;
  a.r = r;
  a.nd = nd;
  a.uniq = s.p.uniqueness_pct;
  a.reject_key = s.reject_key;

  for (int y = ymin; y <= ymax; ++y) {
    hamming(y + r);  // the row entering the window of row y
    const int lo = s.row_lo[y], hi = s.row_hi[y];
    if (hi < lo) continue;
    const std::uint8_t* lm = masked_l ? left_mask.row(y) : nullptr;
    const std::uint8_t* rm = masked_r ? right_mask.row(y) : nullptr;

    // 3. Column sums: moved down from y - 1 where valid, else summed afresh over the ring.
    for (int k = 0; k < 2 * r + 1; ++k) hrows[k] = s.hrow(y - r + k);
    const std::uint8_t* h_in = s.hrow(y + r);
    const std::uint8_t* h_out = s.hrow(y - r - 1 + 2 * r + 2);  // (y - r - 1) mod ring, kept non-negative
    int* crow = s.colsum_row.get();
    for_each_run(s.need_row(y), nw, [&](int ra, int rb) {
      for (int x = ra; x <= rb;) {
        const bool slide = crow[x] == y - 1;
        const int x0 = x;
        while (x <= rb && (crow[x] == y - 1) == slide) crow[x++] = y;
        const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(x0) * dp, n = static_cast<std::ptrdiff_t>(x - x0) * dp;
        if (slide)
          col_slide(s.colsum.get() + off, h_in + off, h_out + off, n);
        else
          col_fresh(s.colsum.get() + off, hrows, 2 * r + 1, off, n);
      }
    });

    // 4. Which right pixels xr = x - d a foreground pixel of this row can match (-xr indexed).
    const std::int16_t* runs = s.runs_row(y);  // found in step 1
    const int n_runs = s.n_runs[y];
    const int xr_lo = lo - dp + 1, xr_hi = hi;
    if (keys) {
      std::fill(rk - xr_hi, rk - xr_lo + 1, std::uint16_t{0xFFFF});
    } else {
      std::fill(rc - xr_hi, rc - xr_lo + 1, kInvalidCost);
      std::fill(rd - xr_hi, rd - xr_lo + 1, static_cast<std::int16_t>(-1));
    }
    const int xr_ok = std::max(xr_lo, r);  // the right window must lie inside the image
    std::fill(rinv - (xr_ok - 1), rinv - xr_lo + 1, kInvalidCost);
    if (xr_ok <= xr_hi) right_candidates(rm, rinv, xr_ok, xr_hi);

    // 5. Window sums, winner, second best, sub-pixel and the right-to-left winner per span.
    std::uint16_t* out = disparity_q4.row(y);
    a.lm = lm;
    a.out = out;
    for (int k = 0; k < n_runs; ++k) {
      a.x0 = runs[2 * k];
      a.x1 = runs[2 * k + 1];
      match_span(a, s.nb);
    }

    // 6. Left-right check. A saturated key: the right pixel's winner again, exactly, from the row's
    //    column sums (rare: a best cost of at least kKeyCostCap).
    const std::int16_t* col = s.colsum.get();
    const auto exact_right_best = [&](int xr) {
      int best_c = kInvalidCost, best = -1;
      if (rinv[-xr] != 0) return best;
      for (int k = 0; k < n_runs; ++k)
        for (int x = std::max<int>(runs[2 * k], xr); x <= std::min<int>(runs[2 * k + 1], xr + nd - 1); ++x) {
          if (lm != nullptr && lm[x] != kLabelForeground) continue;
          int c = 0;
          for (int j = -r; j <= r; ++j) c += col[static_cast<std::ptrdiff_t>(x + j) * dp + (x - xr)];
          if (c < best_c) {
            best_c = c;
            best = x - xr;
          }
        }
      return best;
    };
    const int lr_tol = s.p.lr_tolerance_px;
    if (keys) {
      // Branch-free: a rejected pixel (bd -1) already has out[x] = 0, so it may take any verdict;
      // it reads the key of right pixel x instead.
      for (int k = 0; k < n_runs; ++k) {
        if (s.lr_v4) {
          if (!lr_check_keys_v4(bd, rk, out, runs[2 * k], runs[2 * k + 1], lr_tol, w, dp)) continue;
          for (int x = runs[2 * k]; x <= runs[2 * k + 1]; ++x) {  // rare: saturated right keys
            const int best = bd[x];
            if (best < 0 || key_disparity(rk[-(x - best)]) != -2) continue;
            if (std::abs(exact_right_best(x - best) - best) > lr_tol) out[x] = 0;
          }
          continue;
        }
        for (int x = runs[2 * k]; x <= runs[2 * k + 1]; ++x) {
          const int best = bd[x];
          const int xr = x - std::max(best, 0);
          int right_best = key_disparity(rk[-xr]);
          if (right_best == -2 && best >= 0) [[unlikely]]
            right_best = exact_right_best(xr);
          // Masked, not a branch (rejections are data-dependent).
          const int keep = -static_cast<int>(std::abs(right_best - best) <= lr_tol);
          out[x] = static_cast<std::uint16_t>(out[x] & keep);
        }
      }
    } else {
      for (int k = 0; k < n_runs; ++k)
        for (int x = runs[2 * k]; x <= runs[2 * k + 1]; ++x) {
          const int best = bd[x];
          if (best < 0) continue;
          if (std::abs(rd[-(x - best)] - best) > lr_tol) out[x] = 0;
        }
    }
  }
}

}  // namespace hc::fw
