// firmware/src/stereo_kernels.cpp — the block matcher's kernels over blocks of 16 disparities (GCC/Clang vector extensions).
//
// Vectors are GCC/Clang vector extensions of 16 x int16 (no intrinsics, no headers): the AVX2
// clone (HC_VEC) maps them to 256-bit instructions, the baseline clone to pairs of SSE2 ones, ARM
// to pairs of NEON ones. Vector-typed helpers are always inlined, so no vector crosses a call.
#pragma GCC optimize("O3")
// The vector-typed helpers below are internal and always inlined: the ABI of passing 32-byte
// vectors between functions (what -Wpsabi warns about) never comes into play.
#pragma GCC diagnostic ignored "-Wpsabi"
#include "firmware/stereo_kernels.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "firmware/capacity.hpp"
#include "firmware/front_vec.hpp"
#include "firmware/shadow.hpp"

namespace hc::fw {

namespace {

typedef std::int16_t VecI16 __attribute__((vector_size(32)));
typedef std::uint16_t VecU16 __attribute__((vector_size(32)));
typedef std::uint8_t VecU8 __attribute__((vector_size(16)));
static_assert(sizeof(VecI16) == kLanes * sizeof(std::int16_t));
constexpr int kMaxBlocks = (hc::cap::kMaxDisparity + kLanes - 1) / kLanes;
static_assert(std::endian::native == std::endian::little, "census_span interleaves bytes into little-endian uint16");

#define HC_INL inline __attribute__((always_inline))

HC_INL VecI16 load(const std::int16_t* p) {
  VecI16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
HC_INL VecU16 load(const std::uint16_t* p) {
  VecU16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
HC_INL void store(std::int16_t* p, VecI16 v) { std::memcpy(p, &v, sizeof v); }
HC_INL void store(std::uint16_t* p, VecU16 v) { std::memcpy(p, &v, sizeof v); }
HC_INL VecI16 splat(int v) { return VecI16{} + static_cast<std::int16_t>(v); }
HC_INL VecI16 vmin(VecI16 a, VecI16 b) { return a < b ? a : b; }
HC_INL VecI16 lanes_from(int base) {
  return VecI16{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15} + static_cast<std::int16_t>(base);
}
HC_INL VecU16 vmin(VecU16 a, VecU16 b) { return a < b ? a : b; }
// Minimum of all 16 lanes, in every lane (butterfly).
template <typename V>
HC_INL V hmin(V v) {
  v = vmin(v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7));
  v = vmin(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11));
  v = vmin(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13));
  v = vmin(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14));
  return v;
}

// With at most 64 disparities a cost and its disparity fit one 16-bit key, cost << 6 | d, costs
// saturated at kKeyCostCap (invalid: 0xFFFF): one unsigned minimum gives the winner and, ties to
// the smaller disparity, its cost — exact unless the cost reaches the cap (then the pixel is
// redone with separate value / index minima).
constexpr int kExcludeCentre = 1 << kKeyDispBits;
struct ExcludeTable {
  std::uint16_t v[2 << kKeyDispBits] = {};
  constexpr ExcludeTable() {
    for (int i = -1; i <= 1; ++i) v[kExcludeCentre + i] = 0xFFFF;
  }
};
constexpr ExcludeTable kExcludeTable{};
// kExclude[kExcludeCentre - best + d] = 0xFFFF exactly for d in best - 1 .. best + 1.
constexpr const std::uint16_t* kExclude = kExcludeTable.v;
// Is any lane of a comparison result set?
HC_INL bool any_lane(VecI16 m) {
  typedef std::int16_t VecI16x8 __attribute__((vector_size(16)));
  const VecI16x8 half = __builtin_shufflevector(m, m, 0, 1, 2, 3, 4, 5, 6, 7) |
                        __builtin_shufflevector(m, m, 8, 9, 10, 11, 12, 13, 14, 15);
  std::uint64_t q[2];
  std::memcpy(q, &half, sizeof q);
  return (q[0] | q[1]) != 0;
}
// Lanes moved up by one: lane 0 takes lane 15 of `below`.
template <typename V>
HC_INL V shift_up(V below, V v) {
  return __builtin_shufflevector(below, v, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30);
}

// NB > 0: blocks known at compile time (kept in registers); NB == 0: nb blocks at run time.
// kKeys (at most 64 disparities): the winner searches use (cost, d) keys, and the right-to-left
// window holds keys too (one vector per block instead of a cost and a disparity vector).
template <int NB>
HC_INL void span_impl(const SpanArgs& a, int nb_run) {
  constexpr bool kKeys = NB > 0 && NB * kLanes <= (1 << kKeyDispBits);
  constexpr int kCap = NB > 0 ? NB : kMaxBlocks;
  const int nb = NB > 0 ? NB : nb_run;
  const int dp = a.dp, r = a.r, x0 = a.x0, x1 = a.x1;
  const VecI16 inv = splat(kInvalidCost), none = splat(-1);
  const VecU16 no_key = VecU16{} + 0xFFFF, three = VecU16{} + 3;
  VecI16 sum[kCap] = {}, wc[kCap] = {}, wd[kCap] = {}, lane_d[kCap] = {};
  VecU16 wk[kCap] = {};
  alignas(32) std::int16_t costs[kCap * kLanes];
  // The tail of a pixel (uniqueness, sub-pixel, output) from its winner, costs and second best.
  // For pixels whose keys were exact it runs kLag pixels later, from costs kept in a ring: the
  // next pixels' vector work then does not wait behind this pixel's chain of scalar steps
  // (winner -> cost loads -> division -> output).
  const auto finish = [&a](int x, int best, int c0, bool reject, const std::int16_t* cost) {
    if (reject) {
      a.bd[x] = -1;
      return;
    }
    int q4 = best * 16;
    if (best > 0 && best < a.nd - 1) {
      const int cm = cost[best - 1], cp = cost[best + 1];
      if (cm != kInvalidCost && cp != kInvalidCost) {
        const int den = cm - 2 * c0 + cp;
        const int num = 8 * (cm - cp);
        if (den > 0) q4 += std::clamp((num + (num >= 0 ? den / 2 : -den / 2)) / den, -8, 8);
      }
    }
    a.out[x] = static_cast<std::uint16_t>(best == 0 ? 0 : std::max(q4, 1));
    a.bd[x] = static_cast<std::int16_t>(best);
  };
  constexpr int kLag = 4;  // a power of two
  struct Pending {
    int x, best, c0;
    bool reject;
  };
  alignas(32) std::int16_t ring[kKeys ? kLag : 1][kCap * kLanes];
  Pending pending[kKeys ? kLag : 1];
  int n_seen = 0, n_pending = 0;  // pixels deferred so far, of them not yet finished
  for (int k = 0; k < nb; ++k) {
    lane_d[k] = lanes_from(k * kLanes);
    // Right-to-left window: lane d of block k is right pixel xr = x - k * kLanes - d.
    if constexpr (kKeys) {
      wk[k] = load(a.rk - x0 + k * kLanes);
    } else {
      wc[k] = load(a.rc - x0 + k * kLanes);
      wd[k] = load(a.rd - x0 + k * kLanes);
    }
  }
  const VecI16 dinv = load(a.dinv_last);
  const std::int16_t* col = a.col;
  for (int j = -r; j <= r; ++j) {  // the first window afresh
    const std::int16_t* c = col + static_cast<std::ptrdiff_t>(x0 + j) * dp;
    for (int k = 0; k < nb; ++k) sum[k] += load(c + k * kLanes);
  }
  for (int x = x0; x <= x1; ++x) {
    if (x > x0) {
      const std::int16_t* cin = col + static_cast<std::ptrdiff_t>(x + r) * dp;
      const std::int16_t* cout = col + static_cast<std::ptrdiff_t>(x - r - 1) * dp;
      for (int k = 0; k < nb; ++k) sum[k] += load(cin + k * kLanes) - load(cout + k * kLanes);
      // Right pixel x - dp has seen all its candidates: out of the window, in come x's own.
      if constexpr (kKeys) {
        a.rk[-(x - dp)] = wk[nb - 1][kLanes - 1];
        for (int k = nb - 1; k >= 1; --k) wk[k] = shift_up(wk[k - 1], wk[k]);
        wk[0] = shift_up(no_key, wk[0]);
      } else {
        a.rc[-(x - dp)] = wc[nb - 1][kLanes - 1];
        a.rd[-(x - dp)] = wd[nb - 1][kLanes - 1];
        for (int k = nb - 1; k >= 1; --k) {
          wc[k] = shift_up(wc[k - 1], wc[k]);
          wd[k] = shift_up(wd[k - 1], wd[k]);
        }
        wc[0] = shift_up(inv, wc[0]);
        wd[0] = shift_up(none, wd[0]);
      }
    }
    if (a.lm != nullptr && a.lm[x] != kLabelForeground) {
      a.bd[x] = -1;
      continue;
    }
    VecI16 m[kCap] = {};
    VecI16 vm = inv;
    int c0 = kInvalidCost, best = -1, sc = kInvalidCost;
    bool exact = false;
    if constexpr (kKeys) {
      VecU16 key[kCap] = {}, vk = no_key;
      for (int k = 0; k < nb; ++k) {
        m[k] = sum[k] | load(a.rinv - x + k * kLanes);
        if (k == nb - 1) m[k] |= dinv;
        // An invalid cost (0x7FFF) saturates like a cost >= kKeyCostCap: both go the exact way below.
        key[k] = reinterpret_cast<VecU16>((vmin(m[k], splat(kKeyCostCap)) << kKeyDispBits) | lane_d[k]);
        wk[k] = vmin(wk[k], key[k]);
        vk = vmin(vk, key[k]);
      }
      const int k0 = hmin(vk)[0];
      best = k0 & ((1 << kKeyDispBits) - 1);
      c0 = k0 >> kKeyDispBits;
      // Uniqueness without the second best's value: rejected exactly when a key of a disparity
      // more than one away from the winner is at most reject_key[c0] (cost T, any d; T the largest
      // second-best cost that fails the margin). The winner's lanes d - 1 .. d + 1 are masked out
      // by a sliding window of kExclude. reject_key[c0] is 0 where c0 or T reaches kKeyCostCap:
      // then the exact search below decides.
      const std::uint16_t tk = a.reject_key[c0];
      const std::uint16_t* ex = kExclude + kExcludeCentre - best;
      VecU16 vs = key[0] | load(ex);
      for (int k = 1; k < nb; ++k) vs = vmin(vs, key[k] | load(ex + k * kLanes));
      exact = tk != 0;
      if (exact) {
        const bool reject = any_lane(vs <= (VecU16{} + tk));
        const int slot = n_seen & (kLag - 1);
        if (n_pending == kLag) {  // the oldest pending pixel has this slot
          const Pending& o = pending[slot];
          finish(o.x, o.best, o.c0, o.reject, ring[slot]);
          --n_pending;
        }
        for (int k = 0; k < nb; ++k) store(ring[slot] + k * kLanes, m[k]);
        pending[slot] = Pending{x, best, c0, reject};
        ++n_seen;
        ++n_pending;
        continue;
      }
    } else {
      for (int k = 0; k < nb; ++k) {
        m[k] = sum[k] | load(a.rinv - x + k * kLanes);
        if (k == nb - 1) m[k] |= dinv;
        const VecI16 lt = m[k] < wc[k];
        wc[k] = lt ? m[k] : wc[k];
        wd[k] = lt ? lane_d[k] : wd[k];
        vm = vmin(vm, m[k]);
      }
    }
    if (!exact) {
      if constexpr (kKeys)
        for (int k = 0; k < nb; ++k) vm = vmin(vm, m[k]);
      vm = hmin(vm);
      c0 = vm[0];
      if (c0 == kInvalidCost) {
        a.bd[x] = -1;
        continue;
      }
      // Winner: the smallest disparity with the minimum cost.
      VecI16 vi = inv;
      for (int k = 0; k < nb; ++k) vi = vmin(vi, m[k] == vm ? lane_d[k] : inv);
      best = hmin(vi)[0];
      // Best cost more than one disparity away from the winner.
      VecI16 vs = inv;
      for (int k = 0; k < nb; ++k) {
        const VecU16 off = reinterpret_cast<VecU16>(lane_d[k] - static_cast<std::int16_t>(best - 1));
        vs = vmin(vs, off < three ? inv : m[k]);
      }
      sc = hmin(vs)[0];
    }
    for (int k = 0; k < nb; ++k) store(costs + k * kLanes, m[k]);
    finish(x, best, c0, sc != kInvalidCost && (sc - c0) * 100 <= a.uniq * c0, costs);
  }
  if constexpr (kKeys)
    for (; n_pending > 0; --n_pending) {
      const int slot = (n_seen - n_pending) & (kLag - 1);
      const Pending& o = pending[slot];
      finish(o.x, o.best, o.c0, o.reject, ring[slot]);
    }
  for (int k = 0; k < nb; ++k) {
    if constexpr (kKeys) {
      store(a.rk - x1 + k * kLanes, wk[k]);
    } else {
      store(a.rc - x1 + k * kLanes, wc[k]);
      store(a.rd - x1 + k * kLanes, wd[k]);
    }
  }
}

HC_VEC void span_1(const SpanArgs& a) { span_impl<1>(a, 1); }
HC_VEC void span_2(const SpanArgs& a) { span_impl<2>(a, 2); }
HC_VEC void span_3(const SpanArgs& a) { span_impl<3>(a, 3); }
HC_VEC void span_4(const SpanArgs& a) { span_impl<4>(a, 4); }
HC_VEC void span_n(const SpanArgs& a, int nb) { span_impl<0>(a, nb); }

}  // namespace

HC_VEC void hamming_cols(const std::uint16_t* __restrict cl, const std::uint16_t* __restrict rr, std::uint8_t* __restrict out,
                         int a, int b, int nb) {
  const std::ptrdiff_t dp = static_cast<std::ptrdiff_t>(nb) * kLanes;
  for (int x = a; x <= b; ++x) {
    const VecU16 c = VecU16{} + cl[x];
    const std::uint16_t* p = rr - x;
    std::uint8_t* o = out + x * dp;
    for (int k = 0; k < nb; ++k) {
      VecU16 v = load(p + k * kLanes) ^ c;
      v = v - ((v >> 1) & 0x5555);
      v = (v & 0x3333) + ((v >> 2) & 0x3333);
      v = (v + (v >> 4)) & 0x0F0F;
      v = (v + (v >> 8)) & 0x1F;
      const VecU8 v8 = __builtin_convertvector(v, VecU8);
      std::memcpy(o + k * kLanes, &v8, sizeof v8);
    }
  }
}

#if HC_HAVE_V4
typedef std::uint16_t V4U16x32 __attribute__((vector_size(64)));  // 512-bit kernels (HC_V4, HC_BITALG)
typedef std::uint8_t V4U8x32 __attribute__((vector_size(32)));
// The same with 32 lanes (two blocks) per step; nb even.
HC_V4 void hamming_cols_v4(const std::uint16_t* __restrict cl, const std::uint16_t* __restrict rr,
                           std::uint8_t* __restrict out, int a, int b, int nb) {
  typedef std::uint16_t VecU16x32 __attribute__((vector_size(64)));
  typedef std::uint8_t VecU8x32 __attribute__((vector_size(32)));
  const std::ptrdiff_t dp = static_cast<std::ptrdiff_t>(nb) * kLanes;
  for (int x = a; x <= b; ++x) {
    const VecU16x32 c = VecU16x32{} + cl[x];
    const std::uint16_t* p = rr - x;
    std::uint8_t* o = out + x * dp;
    for (int k = 0; k < nb; k += 2) {
      VecU16x32 v;
      std::memcpy(&v, p + k * kLanes, sizeof v);
      v ^= c;
      v = v - ((v >> 1) & 0x5555);
      v = (v & 0x3333) + ((v >> 2) & 0x3333);
      v = (v + (v >> 4)) & 0x0F0F;
      v = (v + (v >> 8)) & 0x1F;
      const VecU8x32 v8 = __builtin_convertvector(v, VecU8x32);
      std::memcpy(o + k * kLanes, &v8, sizeof v8);
    }
  }
}
// The same with vpopcntw (x86-64-v4 + AVX512-BITALG), 512-bit vectors. NB > 0: blocks known
// at compile time (no loop remainder per pixel); NB == 0: nb blocks at run time.
template <int NB>
HC_INL void hamming_bitalg_impl(const std::uint16_t* __restrict cl, const std::uint16_t* __restrict rr,
                                std::uint8_t* __restrict out, int a, int b, int nb) {
  const std::ptrdiff_t dp = static_cast<std::ptrdiff_t>(NB > 0 ? NB : nb) * kLanes;
  for (int x = a; x <= b; ++x) {
    const std::uint16_t c = cl[x];
    const std::uint16_t* __restrict p = rr - x;
    std::uint8_t* __restrict o = out + x * dp;
    alignas(64) std::uint16_t t[(NB > 0 ? NB : kMaxBlocks) * kLanes];  // 16-bit counts vectorise (vpopcntw)
    for (std::ptrdiff_t i = 0; i < dp; ++i)
      t[i] = static_cast<std::uint16_t>(__builtin_popcount(static_cast<std::uint16_t>(p[i] ^ c)));
    // To bytes 32 lanes at a time (one vpmovwb; 16-lane vectors take three instructions each).
    std::ptrdiff_t i = 0;
    for (; i + 2 * kLanes <= dp; i += 2 * kLanes) {
      V4U16x32 v;
      std::memcpy(&v, t + i, sizeof v);
      const V4U8x32 v8 = __builtin_convertvector(v, V4U8x32);
      std::memcpy(o + i, &v8, sizeof v8);
    }
    for (; i < dp; i += kLanes) {
      const VecU8 v8 = __builtin_convertvector(load(t + i), VecU8);
      std::memcpy(o + i, &v8, sizeof v8);
    }
  }
}
#define HC_BITALG __attribute__((target("arch=x86-64-v4,avx512bitalg,prefer-vector-width=512"), noinline))
HC_BITALG void hamming_bitalg_4(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b) {
  hamming_bitalg_impl<4>(cl, rr, out, a, b, 4);
}
HC_BITALG void hamming_bitalg_2(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b) {
  hamming_bitalg_impl<2>(cl, rr, out, a, b, 2);
}
HC_BITALG void hamming_bitalg_n(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b,
                                int nb) {
  hamming_bitalg_impl<0>(cl, rr, out, a, b, nb);
}
void hamming_cols_bitalg(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b, int nb) {
  if (nb == 4) return hamming_bitalg_4(cl, rr, out, a, b);
  if (nb == 2) return hamming_bitalg_2(cl, rr, out, a, b);
  hamming_bitalg_n(cl, rr, out, a, b, nb);
}
bool hc_cpu_has_bitalg() { return hc_cpu_has_v4() && __builtin_cpu_supports("avx512bitalg"); }

// 32 pixels per step: the keys of right pixels x0 - 64 .. x0 + 31 are three vectors (the reversed
// array holds them in order), and each pixel's key is picked from them by its disparity
// (vpermt2w) instead of a dependent scalar load. Pixels past b keep their output.
HC_V4 bool lr_check_keys_v4(const std::int16_t* __restrict bd, const std::uint16_t* __restrict rk,
                            std::uint16_t* __restrict out, int a, int b, int tol, int w, int dp) {
  typedef std::int16_t VecI16x32 __attribute__((vector_size(64)));
  constexpr int kN = 32;
  const VecI16x32 lane = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15,
                          16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31};
  const VecI16x32 zero{}, tolv = zero + static_cast<std::int16_t>(tol), minus2 = zero - 2;
  const VecI16x32 cap = zero + static_cast<std::int16_t>(kKeyCostCap), dmask = zero + ((1 << kKeyDispBits) - 1);
  VecI16x32 any_exact = zero;
  int x = a;
  // The window rk[-(x0 + 31)] .. rk[-(x0 + 31) + 95] lies in the array (xr >= -(dp - 1), xr <= w - 1).
  for (; x <= b && x + kN - 1 <= w - 1 && x >= 65 - dp; x += kN) {
    const std::uint16_t* win = rk - (x + kN - 1);  // entry j: right pixel x + 31 - j
    VecI16x32 best, o, k0, k1, k2;
    std::memcpy(&best, bd + x, sizeof best);
    std::memcpy(&o, out + x, sizeof o);
    std::memcpy(&k0, win, sizeof k0);
    std::memcpy(&k1, win + kN, sizeof k1);
    std::memcpy(&k2, win + 2 * kN, sizeof k2);
    const VecI16x32 j = (kN - 1 - lane) + (best > zero ? best : zero);  // 0 .. 94
    const VecI16x32 lo = __builtin_shuffle(k0, k1, j), hi = __builtin_shuffle(k2, k2, j);
    const VecI16x32 key = j >= zero + static_cast<std::int16_t>(2 * kN) ? hi : lo;
    const VecI16x32 cost = reinterpret_cast<VecI16x32>(reinterpret_cast<V4U16x32>(key) >> kKeyDispBits);
    const VecI16x32 right_best = cost < cap ? (key & dmask) : minus2;
    const VecI16x32 inside = lane <= zero + static_cast<std::int16_t>(b - x);
    const VecI16x32 exact = (right_best == minus2) & (best >= zero) & inside;
    const VecI16x32 diff = right_best - best;
    const VecI16x32 keep = ((diff > zero ? diff : -diff) <= tolv) | exact | ~inside;
    o &= keep;
    std::memcpy(out + x, &o, sizeof o);
    any_exact |= exact;
  }
  int saturated = 0;
  for (; x <= b; ++x) {
    const int best = bd[x];
    const int right_best = key_disparity(rk[-(x - std::max(best, 0))]);
    const int exact = (right_best == -2) & (best >= 0);
    const int keep = (std::abs(right_best - best) <= tol) | exact;
    out[x] = static_cast<std::uint16_t>(out[x] & -keep);
    saturated |= exact;
  }
  std::int64_t q[8];
  std::memcpy(q, &any_exact, sizeof q);
  return saturated != 0 || (q[0] | q[1] | q[2] | q[3] | q[4] | q[5] | q[6] | q[7]) != 0;
}
#else
void hamming_cols_v4(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b, int nb) {
  hamming_cols(cl, rr, out, a, b, nb);
}
void hamming_cols_bitalg(const std::uint16_t* cl, const std::uint16_t* rr, std::uint8_t* out, int a, int b, int nb) {
  hamming_cols(cl, rr, out, a, b, nb);
}
bool hc_cpu_has_bitalg() { return false; }
bool lr_check_keys_v4(const std::int16_t*, const std::uint16_t*, std::uint16_t*, int, int, int, int, int) { return true; }
#endif

HC_VEC int census_span(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                       const std::uint8_t* __restrict r2, const std::uint8_t* __restrict r3,
                       const std::uint8_t* __restrict c, int x0, int n, std::uint16_t* __restrict out) {
  typedef std::uint8_t VecU8x32 __attribute__((vector_size(32)));
  const auto ld = [](const std::uint8_t* p) {
    VecU8x32 v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  // Bit masks as vectors (lane k of bit[j] = 1 << j): a scalar operand with a run-time shift is
  // rejected at -O0 (GCC cannot prove that the int fits the lane).
  VecU8x32 bit[8];
  for (int j = 0; j < 8; ++j) std::memset(&bit[j], 1 << j, sizeof bit[j]);
  const auto bits4 = [&](const std::uint8_t* rr, VecU8x32 cv, int shift) {
    const VecU8x32 b0 = reinterpret_cast<VecU8x32>(ld(rr - 3) < cv) & bit[shift];
    const VecU8x32 b1 = reinterpret_cast<VecU8x32>(ld(rr - 1) < cv) & bit[shift + 1];
    const VecU8x32 b2 = reinterpret_cast<VecU8x32>(ld(rr + 1) < cv) & bit[shift + 2];
    const VecU8x32 b3 = reinterpret_cast<VecU8x32>(ld(rr + 3) < cv) & bit[shift + 3];
    return (b0 | b1) | (b2 | b3);
  };
  int i = 0;
  for (; i + 32 <= n; i += 32) {
    const int x = x0 + i;
    const VecU8x32 cv = ld(c + x);
    const VecU8x32 lo = bits4(r0 + x, cv, 0) | bits4(r1 + x, cv, 4);  // bits 0..7
    const VecU8x32 hi = bits4(r2 + x, cv, 0) | bits4(r3 + x, cv, 4);  // bits 8..15
    const VecU8x32 a = __builtin_shufflevector(lo, hi, 0, 32, 1, 33, 2, 34, 3, 35, 4, 36, 5, 37, 6, 38, 7, 39, 8, 40,
                                               9, 41, 10, 42, 11, 43, 12, 44, 13, 45, 14, 46, 15, 47);
    const VecU8x32 b = __builtin_shufflevector(lo, hi, 16, 48, 17, 49, 18, 50, 19, 51, 20, 52, 21, 53, 22, 54, 23,
                                               55, 24, 56, 25, 57, 26, 58, 27, 59, 28, 60, 29, 61, 30, 62, 31, 63);
    std::memcpy(out + x, &a, sizeof a);  // little-endian: byte 2k is the low byte of census x + k
    std::memcpy(out + x + 16, &b, sizeof b);
  }
  return i;
}

HC_VEC void right_candidates(const std::uint8_t* __restrict rm, std::int16_t* __restrict rinv, int xr0, int xr1) {
  int xr = xr0;
  const VecI16 inv = splat(kInvalidCost);
  for (; xr + kLanes <= xr1 + 1; xr += kLanes) {
    VecI16 v = VecI16{};
    if (rm != nullptr) {
      VecU8 m;
      std::memcpy(&m, rm + xr, sizeof m);
      const VecI16 fg = reinterpret_cast<VecI16>(__builtin_convertvector(m, VecU16) == kLabelForeground);
      v = fg ? VecI16{} : inv;
    }
    store(rinv - xr - (kLanes - 1), __builtin_shufflevector(v, v, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0));
  }
  for (; xr <= xr1; ++xr) rinv[-xr] = rm == nullptr || rm[xr] == kLabelForeground ? 0 : kInvalidCost;
}

HC_VEC void reverse_copy(const std::uint16_t* __restrict src, std::uint16_t* __restrict dst, int n) {
  int i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    const VecU16 v = load(src + i);
    store(dst - i - (kLanes - 1),
          __builtin_shufflevector(v, v, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0));
  }
  for (; i < n; ++i) dst[-i] = src[i];
}

HC_VEC void col_slide(std::int16_t* __restrict col, const std::uint8_t* __restrict in, const std::uint8_t* __restrict out,
                      std::ptrdiff_t n) {
  for (std::ptrdiff_t i = 0; i < n; ++i) col[i] = static_cast<std::int16_t>(col[i] + in[i] - out[i]);
}

HC_VEC void col_fresh(std::int16_t* __restrict col, const std::uint8_t* const* rows, int n_rows, std::ptrdiff_t off,
                      std::ptrdiff_t n) {
  const std::uint8_t* __restrict r0 = rows[0] + off;
  for (std::ptrdiff_t i = 0; i < n; ++i) col[i] = r0[i];
  for (int k = 1; k < n_rows; ++k) {
    const std::uint8_t* __restrict rk = rows[k] + off;
    for (std::ptrdiff_t i = 0; i < n; ++i) col[i] = static_cast<std::int16_t>(col[i] + rk[i]);
  }
}

void match_span(const SpanArgs& a, int nb) {
  switch (nb) {
    case 1: span_1(a); break;
    case 2: span_2(a); break;
    case 3: span_3(a); break;
    case 4: span_4(a); break;
    default: span_n(a, nb); break;
  }
}

}  // namespace hc::fw
