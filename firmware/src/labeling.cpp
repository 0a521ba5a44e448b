// firmware/src/labeling.cpp — disparity-aware connected components (union-find over a fixed table) and 3D measurement.
#pragma GCC optimize("O3")
// 16-lane vectors live only inside always-inlined helpers and the HC_VEC kernel (no vector crosses a call).
#pragma GCC diagnostic ignored "-Wpsabi"
#include "firmware/labeling.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "firmware/front_vec.hpp"

namespace hc::fw {

namespace {
constexpr std::int64_t div_round(std::int64_t n, std::int64_t d) {  // d > 0
  return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}
std::int32_t clamp32(std::int64_t v) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(v, -2000000000, 2000000000));
}

// Which of a pixel's already-visited neighbours it joins (bit 0 W, 1 NW, 2 N, 3 NE): both have a
// disparity and they differ by at most `step`. Row d's extent is [lo, hi]; dn is the row above
// (nullptr: none). Without a full label table a pixel is labelled exactly when it has a disparity,
// so these are the tests of the per-pixel scan, done branch-free for the row (vectorised).
// nz (0 or kHasDisparity) is or-ed into the flags of every pixel with a disparity.
constexpr unsigned kHasDisparity = 16;
inline unsigned flags_at(const std::uint16_t* d, const std::uint16_t* dn, int x, int lo, int w, int step,
                         unsigned nz = 0) {
  const int v = d[x];
  if (v == 0) return 0;
  const auto joins = [v, step](int n) { return n != 0 && std::abs(v - n) <= step; };
  unsigned f = (x > lo && joins(d[x - 1]) ? 1u : 0u) | nz;
  if (dn) {
    if (x > 0 && joins(dn[x - 1])) f |= 2u;
    if (joins(dn[x])) f |= 4u;
    if (x + 1 < w && joins(dn[x + 1])) f |= 8u;
  }
  return f;
}
// The same for x in [a, b] with lo < a, 1 <= a and b <= w - 2 (every neighbour inside the rows),
// sixteen pixels per step in 16-bit lanes: |v - n| as max - min is exact in 16 bits.
typedef std::uint16_t VecU16 __attribute__((vector_size(32)));
typedef std::uint8_t VecU8 __attribute__((vector_size(16)));
inline __attribute__((always_inline)) VecU16 joins16(VecU16 v, VecU16 n, VecU16 st) {
  const VecU16 zero = VecU16{};
  const VecU16 diff = (v > n ? v : n) - (v < n ? v : n);
  return reinterpret_cast<VecU16>((n != zero) & (diff <= st));
}
HC_VEC void flags_inner(const std::uint16_t* __restrict d, const std::uint16_t* __restrict dn,
                        std::uint8_t* __restrict f, int a, int b, int lo, int w, int step, unsigned nz) {
  const std::uint16_t step16 = static_cast<std::uint16_t>(std::min(step, 0xFFFF));
  const VecU16 st = VecU16{} + step16, zero = VecU16{};
  const VecU16 one = zero + std::uint16_t{1}, two = zero + std::uint16_t{2}, four = zero + std::uint16_t{4},
               eight = zero + std::uint16_t{8}, nzv = zero + static_cast<std::uint16_t>(nz);
  int x = a;
  for (; x + 15 <= b; x += 16) {
    VecU16 v, w0, n0 = zero, n1 = zero, n2 = zero;
    std::memcpy(&v, d + x, sizeof v);
    std::memcpy(&w0, d + x - 1, sizeof w0);
    if (dn) {
      std::memcpy(&n0, dn + x - 1, sizeof n0);
      std::memcpy(&n1, dn + x, sizeof n1);
      std::memcpy(&n2, dn + x + 1, sizeof n2);
    }
    const VecU16 m = (joins16(v, w0, st) & one) | (joins16(v, n0, st) & two) | (joins16(v, n1, st) & four) |
                     (joins16(v, n2, st) & eight) | nzv;
    const VecU8 m8 = __builtin_convertvector(reinterpret_cast<VecU16>(v != zero) & m, VecU8);
    std::memcpy(f + x, &m8, sizeof m8);
  }
  for (; x <= b; ++x) f[x] = static_cast<std::uint8_t>(flags_at(d, dn, x, lo, w, step, nz));
}
// The flags of row d's extent [lo, hi] into f (see flags_at).
void row_flags(const std::uint16_t* d, const std::uint16_t* dn, std::uint8_t* f, int lo, int hi, int w, int step,
               unsigned nz) {
  const int a = std::max(lo + 1, 1), b = std::min(hi, w - 2);
  for (int x = lo; x <= hi && x < a; ++x) f[x] = static_cast<std::uint8_t>(flags_at(d, dn, x, lo, w, step, nz));
  if (a <= b) flags_inner(d, dn, f, a, b, lo, w, step, nz);
  for (int x = std::max(a, b + 1); x <= hi; ++x) f[x] = static_cast<std::uint8_t>(flags_at(d, dn, x, lo, w, step, nz));
}
typedef std::int16_t VecI16x8 __attribute__((vector_size(16)));
typedef std::uint16_t VecU16x8 __attribute__((vector_size(16)));
typedef std::uint32_t VecU32x8 __attribute__((vector_size(32)));
inline std::uint64_t load8(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
// Eight flag bytes as a word whose low byte is the first (the bit tricks below count in that order).
inline std::uint64_t load8_low_first(const std::uint8_t* p) {
  const std::uint64_t v = load8(p);
  if constexpr (std::endian::native == std::endian::little) return v;
  else return __builtin_bswap64(v);
}
// Bit k: bit `bit` of byte k (low byte first) of a word of flag bytes, all eight gathered by one multiply.
inline std::uint32_t gather_bit(std::uint64_t v, int bit) {
  return static_cast<std::uint32_t>((((v >> bit) & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56);
}
// The pixels of the row above joined by eight pixels c .. c + 7 whose flags are v (low byte first):
// bit i is pixel c - 1 + i (0 <= i <= 9), joined by its SE (NW flag), S (N) or SW (NE) neighbour.
inline std::uint32_t joined_above(std::uint64_t v) {
  return gather_bit(v, 1) | gather_bit(v, 2) << 1 | gather_bit(v, 3) << 2;
}
// The sum of d[c .. c + n - 1] (1 <= n; lanes from n on count 0) of eight pixels, in 32-bit lanes;
// d[c + 7] must be readable.
inline __attribute__((always_inline)) VecU32x8 sum8(const std::uint16_t* d, int c, int n) {
  const VecI16x8 lane{0, 1, 2, 3, 4, 5, 6, 7};
  VecI16x8 v;
  std::memcpy(&v, d + c, sizeof v);
  const VecI16x8 kept = v & (lane < static_cast<std::int16_t>(std::min(n, 8)));
  return __builtin_convertvector(reinterpret_cast<VecU16x8>(kept), VecU32x8);
}
// Byte index of the lowest set bit of a non-zero word of byte flags (little-endian byte order).
inline int first_byte(std::uint64_t m) {
  if constexpr (std::endian::native == std::endian::little) return __builtin_ctzll(m) >> 3;
  else return __builtin_clzll(m) >> 3;
}
}  // namespace

StereoGeometry StereoGeometry::make(double baseline_mm, double focal_px, double cx_px, double cy_px) {
  StereoGeometry g;
  g.baseline_q8 = static_cast<std::int64_t>(std::lround(baseline_mm * 256.0));
  g.focal_q8 = static_cast<std::int64_t>(std::lround(focal_px * 256.0));
  g.cx_q4 = static_cast<std::int32_t>(std::lround(cx_px * 16.0));
  g.cy_q4 = static_cast<std::int32_t>(std::lround(cy_px * 16.0));
  return g;
}

bool measure_point(const StereoGeometry& g, std::int32_t u_q4, std::int32_t v_q4, std::int32_t d_q4, std::int32_t& x_mm,
                   std::int32_t& y_mm, std::int32_t& z_mm) {
  return measure_point_q8(g, u_q4, v_q4, d_q4 * 16, x_mm, y_mm, z_mm);
}

bool measure_point_q8(const StereoGeometry& g, std::int32_t u_q4, std::int32_t v_q4, std::int32_t d_q8,
                      std::int32_t& x_mm, std::int32_t& y_mm, std::int32_t& z_mm) {
  if (d_q8 <= 0) return false;
  // z = b f / d: (b_q8 / 256) (f_q8 / 256) / (d_q8 / 256)
  z_mm = clamp32(div_round(g.baseline_q8 * g.focal_q8, std::int64_t{256} * d_q8));
  // x = z (u - u0) / f = b (u - u0) / d: (b_q8 / 256) ((u_q4 - cx_q4) / 16) / (d_q8 / 256)
  x_mm = clamp32(div_round(g.baseline_q8 * (u_q4 - g.cx_q4), std::int64_t{16} * d_q8));
  y_mm = clamp32(div_round(g.baseline_q8 * (v_q4 - g.cy_q4), std::int64_t{16} * d_q8));
  return true;
}

std::int32_t pixels_to_mm(const StereoGeometry& g, std::int32_t px, std::int32_t d_q4) {
  return pixels_to_mm_q8(g, px, d_q4 * 16);
}

std::int32_t pixels_to_mm_q8(const StereoGeometry& g, std::int32_t px, std::int32_t d_q8) {
  if (d_q8 <= 0) return 0;
  return clamp32(div_round(g.baseline_q8 * px, std::int64_t{d_q8}));
}

struct Labeler::Storage {
  std::int32_t labels[hc::cap::kMaxPixels];              // per-pixel scan: provisional label per pixel, 0 = none
  std::int32_t parent[kMaxProvisionalLabels + 1];        // union-find forest; parent[l] <= l
  std::int32_t count[kMaxProvisionalLabels + 1];         // pixels per label
  std::int32_t region_of[kMaxProvisionalLabels + 1];     // root label -> output region index, -1 = none
  struct Stats {                                         // run scan: sums and box per label
    std::int64_t sum_u, sum_v, sum_d;
    std::int16_t min_u, max_u, min_v, max_v;
  };
  Stats stats[kMaxProvisionalLabels + 1];
  // Run scan, rows y and y - 1: the index within its row of the run at each x (+ 8 past), and each
  // run's label and last x.
  std::int16_t run_at[2][hc::cap::kMaxWidth + 16];
  std::int32_t run_label[2][hc::cap::kMaxWidth];
  std::int16_t run_last[2][hc::cap::kMaxWidth];
  std::int64_t sum_u[hc::cap::kMaxRegions], sum_v[hc::cap::kMaxRegions], sum_d[hc::cap::kMaxRegions];
  std::int32_t root_of_region[hc::cap::kMaxRegions];
  std::int16_t row_lo[hc::cap::kMaxHeight], row_hi[hc::cap::kMaxHeight];  // x extent of each row's disparities
  std::uint8_t flags[hc::cap::kMaxWidth + 16];            // one row's neighbour flags (flags_at), zero padding
};

Labeler::Labeler() = default;
Labeler::~Labeler() = default;

bool Labeler::init(int width, int height, const LabelParams& p) {
  if (width <= 0 || height <= 0 || width > hc::cap::kMaxWidth || height > hc::cap::kMaxHeight) return false;
  if (p.disparity_step_q4 < 0 || p.min_region_px < 1 || p.min_fragment_px < 1 || p.merge_mm < 0) return false;
  if (!s_) {
    s_ = std::make_unique<Storage>();
    std::memset(s_->run_at, 0, sizeof s_->run_at);  // only read where the row above has disparities
    std::memset(s_->run_label, 0, sizeof s_->run_label);
    std::memset(s_->run_last, 0, sizeof s_->run_last);
  }
  width_ = width;
  height_ = height;
  p_ = p;
  return true;
}

std::int32_t Labeler::find(std::int32_t a) {
  std::int32_t r = a;
  while (s_->parent[r] != r) r = s_->parent[r];
  while (s_->parent[a] != r) {  // path compression
    const std::int32_t next = s_->parent[a];
    s_->parent[a] = r;
    a = next;
  }
  return r;
}

std::int32_t Labeler::join(std::int32_t a, std::int32_t b) {
  const std::int32_t ra = find(a), rb = find(b);
  if (ra == rb) return ra;
  const std::int32_t lo = std::min(ra, rb), hi = std::max(ra, rb);
  s_->parent[hi] = lo;  // the smaller label stays root, so parent[l] <= l always holds
  return lo;
}

// The regions of the per-pixel scan, a run at a time. A run is a maximal sequence of pixels of a
// row each of which joins its left neighbour (flags bit 0), so it is one piece of one region; its
// pixels' joins to the row above (bits 1-3) are unions with the labels of the runs there. Every
// region's first pixel in raster order starts a run with no join above (anything it joined would
// come earlier), so it takes the region's smallest label, as in the per-pixel scan: the roots come
// in the same order and the region table is chosen the same way. The per-pixel scan takes a new
// label exactly at a run's first pixel when that pixel has no join above; that count is kept, and
// when it passes the table (the per-pixel scan would have left pixels unlabelled) nothing is kept
// and false is returned. Labels here are at most that count, so they fit the table.
HC_VEC bool Labeler::label_runs(ImageView<const std::uint16_t> disp) {
  Storage& s = *s_;
  const int w = width_, h = height_;
  const int step = p_.disparity_step_q4;
  constexpr std::uint64_t kBit0 = 0x0101010101010101ull, kHas = kBit0 * kHasDisparity;
  int n_pixel_labels = 0, n = 0;
  const std::uint16_t* dn = nullptr;  // the row above when it has disparities
  for (int y = 0; y < h; ++y) {
    const std::uint16_t* d = disp.row(y);
    int lo = 0, hi = w - 1;
    nonzero_extent(d, lo, hi);
    if (lo > hi) {
      dn = nullptr;
      continue;
    }
    std::uint8_t* f = s.flags;
    row_flags(d, dn, f, lo, hi, w, step, kHasDisparity);
    std::memset(f + hi + 1, 0, 16);  // ends the scans below within the row
    std::int16_t* cur_at = s.run_at[y & 1];
    const std::int16_t* up_at = s.run_at[(y & 1) ^ 1];
    std::int32_t* cur_label = s.run_label[y & 1];
    const std::int32_t* up_label = s.run_label[(y & 1) ^ 1];
    std::int16_t* cur_last = s.run_last[y & 1];
    const std::int16_t* up_last = s.run_last[(y & 1) ^ 1];
    int n_runs = 0;
    int x = lo;
    for (;;) {
      std::uint64_t m = load8(f + x) & kHas;  // the next pixel with a disparity starts a run
      while (m == 0 && x + 8 <= hi) {
        x += 8;
        m = load8(f + x) & kHas;
      }
      if (m == 0) break;
      x += first_byte(m);
      const int x0 = x;
      const int run = n_runs++;
      std::int32_t l = 0, last = 0;
      std::int64_t sd = 0;
      VecU32x8 sd8{};
      // A label joined from above is united with l when it is not the label united just before.
      const auto take = [&](std::int32_t nl) {
        if (nl != last) {
          last = nl;
          l = l == 0 ? nl : join(l, nl);
        }
      };
      // Eight pixels at a time until the run ends, before the first pixel that does not join its
      // left neighbour (one loop finds the end and does the work; pixels past the end are masked).
      for (int c = x0;; c += 8) {
        const std::uint64_t stop = ~load8(f + c + 1) & kBit0;
        const int n8 = stop != 0 ? first_byte(stop) + 1 : 8;  // pixels of the run from c, at most 8
        if (c + 8 <= w) {
          sd8 += sum8(d, c, n8);
        } else {  // the row's last pixels: d[c + 7] may lie past the image
          for (int k = 0; k < n8; ++k) sd += d[c + k];
        }
        // The pixels above that these join: each lies in one run above (it has a disparity), whose
        // label and last x the row above left behind. Mostly they all lie in one run: then one
        // union for the eight pixels.
        const std::uint64_t fv = load8_low_first(f + c) & (~std::uint64_t{0} >> (64 - 8 * n8));
        std::uint32_t q = joined_above(fv);
        while (q != 0) {
          const int above = up_at[c - 1 + std::countr_zero(q)];
          take(up_label[above]);
          const int next = up_last[above] + 2 - c;  // bit of the first pixel past that run
          if (next >= 10) break;
          q &= ~0u << next;
        }
        for (int k = 0; k < 8; ++k) cur_at[c + k] = static_cast<std::int16_t>(run);  // past the end: rewritten there
        if (stop != 0) {
          x = c + n8 - 1;
          break;
        }
      }
      sd8 += __builtin_shufflevector(sd8, sd8, 4, 5, 6, 7, 0, 1, 2, 3);
      sd8 += __builtin_shufflevector(sd8, sd8, 2, 3, 0, 1, 6, 7, 4, 5);
      sd += sd8[0] + sd8[1];
      n_pixel_labels += (f[x0] & 14u) == 0 ? 1 : 0;
      const int len = x - x0 + 1;
      if (l == 0) {
        if (n >= kMaxProvisionalLabels) return false;
        l = ++n;
        s.parent[l] = l;
        s.count[l] = 0;
        s.stats[l] = Storage::Stats{0, 0, 0, static_cast<std::int16_t>(x0), static_cast<std::int16_t>(x),
                                    static_cast<std::int16_t>(y), static_cast<std::int16_t>(y)};
      }
      Storage::Stats& st = s.stats[l];
      s.count[l] += len;
      st.sum_u += static_cast<std::int64_t>(x0 + x) * len / 2;
      st.sum_v += static_cast<std::int64_t>(y) * len;
      st.sum_d += sd;
      st.min_u = std::min<std::int16_t>(st.min_u, static_cast<std::int16_t>(x0));
      st.max_u = std::max<std::int16_t>(st.max_u, static_cast<std::int16_t>(x));
      st.max_v = static_cast<std::int16_t>(y);  // a label's runs come in row order
      cur_label[run] = l;
      cur_last[run] = static_cast<std::int16_t>(x);
      if (++x > hi) break;
    }
    dn = d;
  }
  if (n_pixel_labels > kMaxProvisionalLabels) return false;
  n_labels_ = n_pixel_labels;
  n_table_ = n;
  return true;
}

// Pass 1 of the per-pixel scan: provisional labels per pixel, equivalences, pixel counts.
void Labeler::label_pixels(ImageView<const std::uint16_t> disp) {
  Storage& s = *s_;
  n_labels_ = 0;
  overflow_px_ = 0;
  const int w = width_, h = height_;
  const int step = p_.disparity_step_q4;
  const auto close = [step](int a, int b) { return std::abs(a - b) <= step; };

  // Labels are written (and read) only within each row's extent [row_lo, row_hi] of disparities;
  // outside it they are 0.
  for (int y = 0; y < h; ++y) {
    const std::uint16_t* d = disp.row(y);
    int lo = 0, hi = w - 1;  // the row's extent of disparities (w, -1 when none)
    nonzero_extent(d, lo, hi);
    if (lo > hi) lo = w, hi = -1;
    s.row_lo[y] = static_cast<std::int16_t>(lo);
    s.row_hi[y] = static_cast<std::int16_t>(hi);
    const std::uint16_t* dn = y > 0 && s.row_hi[y - 1] >= s.row_lo[y - 1] ? disp.row(y - 1) : nullptr;
    const int nlo = dn ? s.row_lo[y - 1] : 0, nhi = dn ? s.row_hi[y - 1] : -1;
    std::int32_t* lab = s.labels + static_cast<std::ptrdiff_t>(y) * w;
    const std::int32_t* labn = lab - w;
    if (hi < lo) continue;
    // Fast path: while no pixel can find the label table full (this row cannot fill it and none has
    // so far), the neighbour tests come from the branch-free flags; the joins are made in the same
    // order as below, so labels, table and regions are the same.
    if (overflow_px_ == 0 && n_labels_ + (hi - lo + 1) <= kMaxProvisionalLabels) {
      std::uint8_t* f = s.flags;
      row_flags(d, dn, f, lo, hi, w, step, 0);
      for (int x = lo; x <= hi; ++x) {
        if (d[x] == 0) {
          lab[x] = 0;
          for (std::uint64_t v = 0; x + 4 <= hi; x += 4) {  // four pixels without disparity at a time
            std::memcpy(&v, d + x + 1, sizeof v);
            if (v != 0) break;
            lab[x + 1] = lab[x + 2] = lab[x + 3] = lab[x + 4] = 0;
          }
          continue;
        }
        const unsigned fx = f[x];
        std::int32_t l = 0;
        if (fx != 0) {
          if (fx & 1u) l = lab[x - 1];
          const auto up = [&](std::int32_t nl) {
            if (nl != l) l = l == 0 ? nl : join(l, nl);  // nl == l: already joined
          };
          if (fx & 2u) up(labn[x - 1]);
          if (fx & 4u) up(labn[x]);
          if (fx & 8u) up(labn[x + 1]);
        }
        if (l == 0) {
          l = ++n_labels_;
          s.parent[l] = l;
          s.count[l] = 0;
        }
        lab[x] = l;
        ++s.count[l];
      }
      continue;
    }
    for (int x = lo; x <= hi; ++x) {
      const int dv = d[x];
      if (dv == 0) {
        lab[x] = 0;
        // Skip four pixels without disparity at a time.
        for (std::uint64_t v = 0; x + 4 <= hi; x += 4) {
          std::memcpy(&v, d + x + 1, sizeof v);
          if (v != 0) break;
          lab[x + 1] = lab[x + 2] = lab[x + 3] = lab[x + 4] = 0;
        }
        continue;
      }
      std::int32_t l = 0;
      const auto consider = [&](std::int32_t nl, int nd) {
        if (nl == 0 || nl == l || !close(dv, nd)) return;  // nl == l: already joined
        l = l == 0 ? nl : join(l, nl);
      };
      if (x > lo) consider(lab[x - 1], d[x - 1]);
      if (dn) {
        if (x - 1 >= nlo && x - 1 <= nhi) consider(labn[x - 1], dn[x - 1]);
        if (x >= nlo && x <= nhi) consider(labn[x], dn[x]);
        if (x + 1 >= nlo && x + 1 <= nhi) consider(labn[x + 1], dn[x + 1]);
      }
      if (l == 0) {
        if (n_labels_ >= kMaxProvisionalLabels) {  // table full: this pixel stays unlabeled
          ++overflow_px_;
          lab[x] = 0;
          continue;
        }
        l = ++n_labels_;
        s.parent[l] = l;
        s.count[l] = 0;
      }
      lab[x] = l;
      ++s.count[l];
    }
  }

  n_table_ = n_labels_;
}

int Labeler::select_regions(Region* out, int out_capacity) {
  Storage& s = *s_;
  int n_out = 0;
  for (std::int32_t l = 1; l <= n_table_; ++l) {
    s.region_of[l] = -1;
    if (s.parent[l] != l || s.count[l] < p_.min_fragment_px) continue;
    int slot = n_out;
    if (n_out >= out_capacity) {  // full: the smallest region kept so far gives way to a larger one
      int smallest = 0;
      for (int i = 1; i < n_out; ++i)
        if (s.count[s.root_of_region[i]] < s.count[s.root_of_region[smallest]]) smallest = i;
      ++dropped_regions_;
      if (s.count[s.root_of_region[smallest]] >= s.count[l]) continue;
      s.region_of[s.root_of_region[smallest]] = -1;
      slot = smallest;
    } else {
      ++n_out;
    }
    s.region_of[l] = slot;
    s.root_of_region[slot] = l;
  }
  for (int i = 0; i < n_out; ++i) {
    s.sum_u[i] = s.sum_v[i] = s.sum_d[i] = 0;
    out[i] = Region{};
    out[i].min_u = static_cast<std::int16_t>(width_);
    out[i].min_v = static_cast<std::int16_t>(height_);
    out[i].max_u = out[i].max_v = -1;
  }
  return n_out;
}

int Labeler::label(ImageView<const std::uint16_t> disp, Region* out, int out_capacity) {
  Storage& s = *s_;
  n_labels_ = n_table_ = 0;
  overflow_px_ = 0;
  dropped_regions_ = 0;
  if (!disp.valid() || disp.width != width_ || disp.height != height_ || out_capacity <= 0) return 0;
  const int w = width_, h = height_;
  const bool runs = label_runs(disp);
  if (!runs) label_pixels(disp);

  // Resolve: counts (and the run scan's sums and boxes) to roots (parent[l] <= l, so roots are
  // final after one pass), pick regions.
  for (std::int32_t l = n_table_; l >= 1; --l) {
    const std::int32_t r = find(l);
    if (r == l) continue;
    s.count[r] += s.count[l];
    if (!runs) continue;
    Storage::Stats& a = s.stats[r];
    const Storage::Stats& b = s.stats[l];
    a.sum_u += b.sum_u;
    a.sum_v += b.sum_v;
    a.sum_d += b.sum_d;
    a.min_u = std::min(a.min_u, b.min_u);
    a.max_u = std::max(a.max_u, b.max_u);
    a.min_v = std::min(a.min_v, b.min_v);
    a.max_v = std::max(a.max_v, b.max_v);
  }
  const int n_out = select_regions(out, out_capacity);
  if (n_out == 0) return 0;

  if (runs) {
    for (int i = 0; i < n_out; ++i) {
      const std::int32_t r = s.root_of_region[i];
      const Storage::Stats& st = s.stats[r];
      Region& g = out[i];
      g.n_px = s.count[r];
      s.sum_u[i] = st.sum_u;
      s.sum_v[i] = st.sum_v;
      s.sum_d[i] = st.sum_d;
      g.min_u = st.min_u;
      g.max_u = st.max_u;
      g.min_v = st.min_v;
      g.max_v = st.max_v;
    }
  } else {
    for (std::int32_t l = 1; l <= n_table_; ++l)
      if (s.parent[l] != l) s.region_of[l] = s.region_of[s.parent[l]];  // parent is already a root here
    // Pass 2: statistics per region.
    for (int y = 0; y < h; ++y) {
      const std::uint16_t* d = disp.row(y);
      const std::int32_t* lab = s.labels + static_cast<std::ptrdiff_t>(y) * w;
      for (int x = s.row_lo[y]; x <= s.row_hi[y]; ++x) {
        const std::int32_t l = lab[x];
        if (l == 0) {  // no disparity means no label: skip four such pixels at a time
          for (std::uint64_t v = 0; x + 4 <= s.row_hi[y]; x += 4) {
            std::memcpy(&v, d + x + 1, sizeof v);
            if (v != 0) break;
          }
          continue;
        }
        const int r = s.region_of[l];
        if (r < 0) continue;
        // A run of pixels with the same label is added at once (same sums, fewer memory updates).
        const int x0 = x;
        std::int64_t sd = d[x];
        while (x < s.row_hi[y] && lab[x + 1] == l) sd += d[++x];
        const int n = x - x0 + 1;
        Region& g = out[r];
        g.n_px += n;
        s.sum_u[r] += static_cast<std::int64_t>(x0 + x) * n / 2;
        s.sum_v[r] += static_cast<std::int64_t>(y) * n;
        s.sum_d[r] += sd;
        g.min_u = std::min<std::int16_t>(g.min_u, static_cast<std::int16_t>(x0));
        g.max_u = std::max<std::int16_t>(g.max_u, static_cast<std::int16_t>(x));
        g.min_v = std::min<std::int16_t>(g.min_v, static_cast<std::int16_t>(y));
        g.max_v = std::max<std::int16_t>(g.max_v, static_cast<std::int16_t>(y));
      }
    }
  }
  for (int i = 0; i < n_out; ++i) {
    Region& g = out[i];
    const std::int64_t n = std::max(1, g.n_px);
    g.cog_u_q4 = static_cast<std::int32_t>(div_round(s.sum_u[i] * 16, n));
    g.cog_v_q4 = static_cast<std::int32_t>(div_round(s.sum_v[i] * 16, n));
    g.disparity_q8 = static_cast<std::int32_t>(div_round(s.sum_d[i] * 16, n));
  }
  return n_out;
}

bool measure_region(const StereoGeometry& g, const LabelParams& p, const Region& r, Measurement& m) {
  m = Measurement{};
  if (!measure_point_q8(g, r.cog_u_q4, r.cog_v_q4, r.disparity_q8, m.x_mm, m.y_mm, m.z_mm)) return false;
  m.u_q4 = r.cog_u_q4;
  m.v_q4 = r.cog_v_q4;
  m.d_q8 = r.disparity_q8;
  m.n_px = r.n_px;
  m.min_u = r.min_u;
  m.min_v = r.min_v;
  m.max_u = r.max_u;
  m.max_v = r.max_v;
  m.width_mm = pixels_to_mm_q8(g, r.max_u - r.min_u + 1, r.disparity_q8);
  m.height_mm = pixels_to_mm_q8(g, r.max_v - r.min_v + 1, r.disparity_q8);
  std::int32_t tx, tz;
  measure_point_q8(g, r.cog_u_q4, r.min_v * 16, r.disparity_q8, tx, m.top_y_mm, tz);
  const bool cut = p.image_height > 0 && (r.min_v <= p.border_rows || r.max_v >= p.image_height - 1 - p.border_rows);
  if (m.height_mm < (cut ? p.cut_min_height_mm : p.min_height_mm) || m.height_mm > p.max_height_mm) return false;
  return m.width_mm >= p.min_width_mm && m.width_mm <= p.max_width_mm;
}

int measure_regions(const StereoGeometry& g, const LabelParams& p, Region* regions, int n_regions,
                    Measurement* out, int out_capacity, std::uint32_t* dropped, int* n_merged) {
  // Merge fragments: O(n^2) over at most kMaxRegions regions, repeated until nothing merges (each
  // merge removes one region, so at most n rounds; in practice one or two).
  bool merged = p.merge_mm > 0;
  while (merged) {
    merged = false;
    for (int i = 0; i < n_regions && !merged; ++i) {
      std::int32_t xi, yi, zi;
      if (!measure_point_q8(g, regions[i].cog_u_q4, regions[i].cog_v_q4, regions[i].disparity_q8, xi, yi, zi)) continue;
      for (int j = i + 1; j < n_regions; ++j) {
        Region& a = regions[i];
        const Region& b = regions[j];
        if (b.max_u < a.min_u || a.max_u < b.min_u) continue;  // columns do not overlap (pieces of a split touch)
        std::int32_t xj, yj, zj;
        if (!measure_point_q8(g, b.cog_u_q4, b.cog_v_q4, b.disparity_q8, xj, yj, zj)) continue;
        // Separation along up and across it (integer mm; |up| = 4096).
        const std::int64_t dx = xi - xj, dy = yi - yj, dz = zi - zj;
        const std::int64_t along = (dx * p.up_q12[0] + dy * p.up_q12[1] + dz * p.up_q12[2]) / 4096;
        const std::int64_t across2 = dx * dx + dy * dy + dz * dz - along * along;
        if (across2 > std::int64_t{p.merge_mm} * p.merge_mm || std::abs(along) > p.merge_vertical_mm) continue;
        const std::int64_t na = a.n_px, nb = b.n_px, n = na + nb;
        a.cog_u_q4 = static_cast<std::int32_t>(div_round(a.cog_u_q4 * na + b.cog_u_q4 * nb, n));
        a.cog_v_q4 = static_cast<std::int32_t>(div_round(a.cog_v_q4 * na + b.cog_v_q4 * nb, n));
        a.disparity_q8 = static_cast<std::int32_t>(div_round(a.disparity_q8 * na + b.disparity_q8 * nb, n));
        a.n_px = static_cast<std::int32_t>(n);
        a.min_u = std::min(a.min_u, b.min_u);
        a.max_u = std::max(a.max_u, b.max_u);
        a.min_v = std::min(a.min_v, b.min_v);
        a.max_v = std::max(a.max_v, b.max_v);
        regions[j] = regions[--n_regions];
        merged = true;
        break;
      }
    }
  }
  if (n_merged) *n_merged = n_regions;
  int n = 0;
  for (int i = 0; i < n_regions; ++i) {
    const Region& r = regions[i];
    if (r.n_px < p.min_region_px) continue;
    Measurement m;
    if (!measure_region(g, p, r, m)) continue;
    if (n >= out_capacity) {
      if (dropped) ++*dropped;
      continue;
    }
    out[n++] = m;
  }
  return n;
}

}  // namespace hc::fw
