// firmware/src/background.cpp — running-median learning, then Moro's auto-adaptive per-pixel threshold.
//
// Per sample (pixel x channel): background bg_q8 and spread sp_q8 (mean absolute deviation), both in
// 1/256 grey level, uint16. All integer; one pass over the frame per apply().
#pragma GCC optimize("O3")
// 16-sample vectors live only inside always-inlined helpers and HC_VEC kernels (no vector crosses a call).
#pragma GCC diagnostic ignored "-Wpsabi"
#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <utility>

#include "firmware/background.hpp"
#include "firmware/capacity.hpp"
#include "firmware/shadow.hpp"
#include "firmware/front_vec.hpp"

namespace hc::fw {

struct BackgroundModel::State {
  int w = 0, h = 0, c = 0;
  BackgroundParams p;
  int frames_learned = 0;   // frames seen since the last (re)learn start
  int settle_left = 0;      // frames of settling still to run (settle_row), after learning
  bool learning = true;
  bool seeded = false;      // the first frame has initialised bg
  int global_run = 0;       // consecutive frames with most pixels foreground
  std::uint32_t global_changes = 0;
  std::uint32_t gain_rescales = 0;  // of them, followed by scaling the model (no relearn)
  std::uint32_t fg_px = 0;
  std::unique_ptr<std::uint16_t[]> bg_q8, sp_q8;
  std::unique_ptr<std::uint8_t[]> bg8;  // background() image, rows packed
  std::unique_ptr<std::uint8_t[]> exceed, pixel_fg;  // one row of samples: scratch for apply()
  std::unique_ptr<std::uint8_t[]> alt;                // learning: the challenger per sample (learn_row)
  std::unique_ptr<std::uint8_t[]> count_bg, count_alt;  // learning: votes per pixel
  std::unique_ptr<std::uint8_t[]> row_weak;            // settling: 1 where the row has a weak pixel
  bool v4 = false;          // the CPU runs the 512-bit (HC_V4) kernels
};

BackgroundModel::BackgroundModel() = default;
BackgroundModel::~BackgroundModel() = default;
BackgroundModel::BackgroundModel(BackgroundModel&&) noexcept = default;
BackgroundModel& BackgroundModel::operator=(BackgroundModel&&) noexcept = default;

bool BackgroundModel::init(int width, int height, int channels, const BackgroundParams& p) {
  if (width <= 0 || height <= 0 || width > hc::cap::kMaxWidth || height > hc::cap::kMaxHeight) return false;
  if (channels != 1 && channels != 3) return false;
  if (p.learn_frames < 1 || p.rate_shift_bg < 0 || p.rate_shift_bg > 15 || p.rate_shift_fg < p.rate_shift_bg ||
      p.rate_shift_fg > 15 || p.min_threshold < 0 || p.min_threshold > 255 || p.k_sigma_q4 < 0 ||
      p.k_sigma_q4 > 1024 || p.learn_step < 1 || p.learn_step > 255 || p.global_change_pct < 1 ||
      p.global_change_pct > 100 || p.global_change_frames < 0)
    return false;
  auto s = std::unique_ptr<State>(new (std::nothrow) State);
  if (!s) return false;
  const std::size_t n = static_cast<std::size_t>(width) * height * channels;
  s->bg_q8.reset(new (std::nothrow) std::uint16_t[n]());
  s->sp_q8.reset(new (std::nothrow) std::uint16_t[n]());
  s->bg8.reset(new (std::nothrow) std::uint8_t[n]());
  s->exceed.reset(new (std::nothrow) std::uint8_t[static_cast<std::size_t>(width) * channels]);
  s->pixel_fg.reset(new (std::nothrow) std::uint8_t[static_cast<std::size_t>(width) * channels]);
  s->alt.reset(new (std::nothrow) std::uint8_t[n]());
  s->count_bg.reset(new (std::nothrow) std::uint8_t[static_cast<std::size_t>(width) * height]());
  s->count_alt.reset(new (std::nothrow) std::uint8_t[static_cast<std::size_t>(width) * height]());
  s->row_weak.reset(new (std::nothrow) std::uint8_t[static_cast<std::size_t>(height)]());
  if (!s->bg_q8 || !s->sp_q8 || !s->bg8 || !s->exceed || !s->pixel_fg || !s->alt || !s->count_bg || !s->count_alt ||
      !s->row_weak)
    return false;
  s->w = width;
  s->h = height;
  s->c = channels;
  s->p = p;
  s->v4 = hc_cpu_has_v4();
  s_ = std::move(s);
  return true;
}

namespace {

constexpr int kMinLearnStep_q8 = 32;  // 1/8 grey level
// N samples per vector step: 16 (256-bit vectors; AVX2, SSE2 pairs, NEON quads) or 32 (HC_V4).
template <int N>
struct Lanes {
  typedef std::uint16_t U16 __attribute__((vector_size(2 * N)));  // GCC/Clang vector extension
  typedef std::uint8_t U8 __attribute__((vector_size(N)));
  typedef std::int8_t S8 __attribute__((vector_size(N)));
  typedef std::int16_t S16 __attribute__((vector_size(2 * N)));
};

// A frame votes for a candidate within this of it in every channel: twice the smallest threshold
// (24 levels by default), never under 8 levels, so that a min_threshold of 0 still tolerates noise.
inline int vote_match_q8(const BackgroundParams& p) { return std::max(2 * p.min_threshold, 8) << 8; }

// A pixel whose background won the learning vote by fewer net votes than this is weak: it settles.
inline int settle_weak_votes(const BackgroundParams& p) { return std::min(255, p.learn_frames / 2); }

// Whether a pixel (c samples) is near the background and near the challenger: every channel within match_q8.
struct Near {
  bool bg, alt;
};
inline Near near_candidates(const std::uint8_t* in, const std::uint16_t* bg, const std::uint8_t* alt, int c, bool has_alt,
                            int match_q8) {
  Near n{true, has_alt};
  for (int k = 0; k < c; ++k) {
    const int v = in[k] << 8;
    n.bg = n.bg && std::abs(v - bg[k]) <= match_q8;
    n.alt = n.alt && std::abs(v - (alt[k] << 8)) <= match_q8;
  }
  return n;
}

// The challenger becomes the background (its spread starts again); the old background, the challenger.
inline void promote_alt(std::uint16_t* bg, std::uint16_t* sp, std::uint8_t* bg8, std::uint8_t* alt,
                        std::uint8_t* count_bg, std::uint8_t* count_alt, int c) {
  for (int k = 0; k < c; ++k) {
    const std::uint8_t old = bg8[k];
    bg[k] = static_cast<std::uint16_t>(alt[k] << 8);
    bg8[k] = alt[k];
    sp[k] = 0;
    alt[k] = old;
  }
  std::swap(*count_bg, *count_alt);
}

// One row while settling (the learn_frames after learning), at the pixels the learning left weak
// (fewer than `weak` net votes: a crowd covered them on most frames): the vote goes on, without
// votes against the background, so that the floor a crowd hid is taken as soon as it has shown
// itself more often than what was learnt, while a passer-by must stay longer than that. The values
// themselves are updated by the running model.
void settle_row(const std::uint8_t* __restrict in, std::uint16_t* __restrict bg, std::uint16_t* __restrict sp,
                std::uint8_t* __restrict bg8, std::uint8_t* __restrict alt, std::uint8_t* __restrict count_bg,
                std::uint8_t* __restrict count_alt, int w, int c, int weak, int match_q8) {
  for (int x = 0; x < w; ++x) {
    if (count_bg[x] >= weak) continue;
    const int o = x * c;
    const auto [near_bg, near_alt] = near_candidates(in + o, bg + o, alt + o, c, count_alt[x] > 0, match_q8);
    if (near_bg) {
      ++count_bg[x];
    } else if (near_alt) {
      for (int k = 0; k < c; ++k) alt[o + k] = static_cast<std::uint8_t>(alt[o + k] + std::clamp(in[o + k] - alt[o + k], -1, 1));
      if (++count_alt[x] > count_bg[x]) promote_alt(bg + o, sp + o, bg8 + o, alt + o, count_bg + x, count_alt + x, c);
    } else if (count_alt[x] == 0) {
      std::memcpy(alt + o, in + o, static_cast<std::size_t>(c));
      count_alt[x] = 1;
    } else {
      --count_alt[x];
    }
  }
}

// One row of pixels while learning. Each pixel keeps two candidates for its background: the
// background itself (bg, count_bg) and a challenger (alt, count_alt), and votes as Misra and Gries'
// frequent-items count with two counters: a frame near a candidate (every channel within
// match_q8) moves it by the running median's clamped step and counts for it; a frame near neither
// counts against both, and replaces a spent challenger; a challenger with more votes than the
// background takes its place. The background is then what the pixel showed most often, even when a
// crowd covers it on most frames with people of many colours, each seen briefly. A running median
// alone was dragged along by every walker and kept their trails (dense's gallery), and its
// deviation, learnt as a mean, reached its cap wherever a crowd had walked, which blinded the model
// for seconds after learning. The spread learns from the frames that matched the background.
void learn_row(const std::uint8_t* __restrict in, std::uint16_t* __restrict bg, std::uint16_t* __restrict sp,
               std::uint8_t* __restrict bg8, std::uint8_t* __restrict alt, std::uint8_t* __restrict count_bg,
               std::uint8_t* __restrict count_alt, int w, int c, bool first, int step_q8, int match_q8) {
  if (first) {
    for (int i = 0; i < w * c; ++i) {
      bg[i] = static_cast<std::uint16_t>(in[i] << 8);
      sp[i] = 0;
      bg8[i] = in[i];
      alt[i] = in[i];
    }
    std::memset(count_bg, 1, static_cast<std::size_t>(w));
    std::memset(count_alt, 0, static_cast<std::size_t>(w));
    return;
  }
  const int step = std::max(1, step_q8 >> 8);  // the challenger is kept in whole grey levels
  for (int x = 0; x < w; ++x) {
    const int o = x * c;
    const auto [near_bg, near_alt] = near_candidates(in + o, bg + o, alt + o, c, count_alt[x] > 0, match_q8);
    if (near_bg) {
      for (int k = 0; k < c; ++k) {
        const int diff = (in[o + k] << 8) - bg[o + k];
        bg[o + k] = static_cast<std::uint16_t>(bg[o + k] + std::clamp(diff, -step_q8, step_q8));
        sp[o + k] = static_cast<std::uint16_t>(sp[o + k] + ((std::abs(diff) - sp[o + k]) >> 3));
        bg8[o + k] = static_cast<std::uint8_t>((bg[o + k] + 128) >> 8);
      }
      if (count_bg[x] < 255) ++count_bg[x];
      continue;
    }
    if (near_alt) {
      for (int k = 0; k < c; ++k)
        alt[o + k] = static_cast<std::uint8_t>(alt[o + k] + std::clamp(in[o + k] - alt[o + k], -step, step));
      if (count_alt[x] < 255) ++count_alt[x];
    } else if (count_alt[x] == 0) {
      std::memcpy(alt + o, in + o, static_cast<std::size_t>(c));
      count_alt[x] = 1;
    } else {
      --count_alt[x];
      if (count_bg[x] > 0) --count_bg[x];
    }
    if (count_alt[x] > count_bg[x]) promote_alt(bg + o, sp + o, bg8 + o, alt + o, count_bg + x, count_alt + x, c);
  }
}

// The threshold test of N samples in 16-bit lanes (whole k, see exceed_impl): all ones where
// |I - B| > max(min_threshold, k * spread).
template <int N>
struct ExceedConsts {
  typename Lanes<N>::U16 k, thr_min, sp_max, all;
};
template <int N>
inline __attribute__((always_inline)) typename Lanes<N>::U16 exceeds(typename Lanes<N>::U16 a, typename Lanes<N>::U16 b0,
                                                                    typename Lanes<N>::U16 s0, const ExceedConsts<N>& c) {
  typedef typename Lanes<N>::U16 VecU16;
  const VecU16 ad = (a > b0 ? a : b0) - (a < b0 ? a : b0);  // |I - B| as max - min
  VecU16 thr = s0 > c.sp_max ? c.all : s0 * c.k;
  thr = thr > c.thr_min ? thr : c.thr_min;
  return reinterpret_cast<VecU16>(ad > thr);
}

// Pass A: per sample, outside the adaptive threshold? With a whole k (k_q4 a multiple of 16, the
// default 3.0) the threshold k * spread is a 16-bit product saturated at 0xFFFF (which no |I - B| <=
// 0xFF00 exceeds, like the exact product), so sixteen samples go per step in 16-bit lanes.
template <int N>
inline __attribute__((always_inline)) void exceed_impl(const std::uint8_t* __restrict in, const std::uint16_t* __restrict bg,
                       const std::uint16_t* __restrict sp, std::uint8_t* __restrict f, int n, int min_thr_q8, int k_q4) {
  int i = 0;
  if (k_q4 % 16 == 0) {
    const int k = k_q4 / 16;
    const std::uint16_t k16 = static_cast<std::uint16_t>(k), thr16 = static_cast<std::uint16_t>(min_thr_q8);
    const std::uint16_t sp_max16 = static_cast<std::uint16_t>(k == 0 ? 0xFFFF : 0xFFFF / k);  // above: k * sp > 0xFFFF
    const std::uint16_t all16 = 0xFFFF, one16 = 1;
    typedef typename Lanes<N>::U16 VecU16;
    typedef typename Lanes<N>::U8 VecU8;
    const VecU16 kv = VecU16{} + k16, thr_min = VecU16{} + thr16, sp_max = VecU16{} + sp_max16;
    const VecU16 one = VecU16{} + one16;
    const ExceedConsts<N> ec{kv, thr_min, sp_max, VecU16{} + all16};
    for (; i + N <= n; i += N) {
      VecU8 in8;
      VecU16 b0, s0;
      std::memcpy(&in8, in + i, sizeof in8);
      std::memcpy(&b0, bg + i, sizeof b0);
      std::memcpy(&s0, sp + i, sizeof s0);
      const VecU16 a = __builtin_convertvector(in8, VecU16) << 8;
      const VecU8 e = __builtin_convertvector(exceeds(a, b0, s0, ec) & one, VecU8);
      std::memcpy(f + i, &e, sizeof e);
    }
  }
  for (; i < n; ++i) {
    const int ad = std::abs((in[i] << 8) - bg[i]);
    const int thr = std::max(min_thr_q8, (k_q4 * sp[i]) >> 4);
    f[i] = ad > thr ? 1 : 0;
  }
}
HC_VEC void exceed_row(const std::uint8_t* __restrict in, const std::uint16_t* __restrict bg,
                       const std::uint16_t* __restrict sp, std::uint8_t* __restrict f, int n, int min_thr_q8, int k_q4) {
  exceed_impl<16>(in, bg, sp, f, n, min_thr_q8, k_q4);
}
#if HC_HAVE_V4
HC_V4 void exceed_row_v4(const std::uint8_t* __restrict in, const std::uint16_t* __restrict bg,
                         const std::uint16_t* __restrict sp, std::uint8_t* __restrict f, int n, int min_thr_q8, int k_q4) {
  exceed_impl<32>(in, bg, sp, f, n, min_thr_q8, k_q4);
}
#endif


// Rounded shifts of a magnitude D >= 0 in 16 bits, no overflow (the 32-bit forms below add first):
// up(D) = (D + 2^(s-1)) >> s, down(D) = -((-D + 2^(s-1)) >> s) = (D + 2^(s-1) - 1) >> s (D >= 1).
// Both are ((m >> (s - 1)) + 1) >> 1 with m = D (up) or D - 1 (down), so one m serves both shifts.
template <typename V>
inline __attribute__((always_inline)) V round_shift(V d, V m, int s) {
  return s == 0 ? d : static_cast<V>(((m >> (s - 1)) + 1) >> 1);
}

// The update of N samples (see update_impl): fg all ones where the sample's pixel is foreground.
template <int N>
inline __attribute__((always_inline)) void update_vec(typename Lanes<N>::U16 a, typename Lanes<N>::U16 b0,
                                                      typename Lanes<N>::U16 s0, typename Lanes<N>::U16 fg, int sb, int sf,
                                                      typename Lanes<N>::U16& b, typename Lanes<N>::U16& s1) {
  typedef typename Lanes<N>::U16 VecU16;
  const VecU16 lo = a < b0 ? a : b0;
  const VecU16 up = reinterpret_cast<VecU16>(lo == b0);  // I >= B
  const VecU16 d = (a > b0 ? a : b0) - lo;                 // |I - B|, >= 1 where !up
  const VecU16 m = d + ~up;  // up is all ones where I >= B: m = d there, d - 1 elsewhere
  const VecU16 step = fg ? round_shift(d, m, sf) : round_shift(d, m, sb);
  b = up ? b0 + step : b0 - step;
  // Spread (background pixels): s + ((|I - B| - s) >> sb), the negative case as a magnitude:
  // s - (((s - d - 1) >> sb) + 1) = s + ~((~(d - s)) >> sb), i.e. both cases are
  // s + ((((d - s) ^ n) >> sb) ^ n) with n all ones where d < s.
  const VecU16 shrink = reinterpret_cast<VecU16>(d < s0);
  const VecU16 s_new = s0 + ((((d - s0) ^ shrink) >> sb) ^ shrink);
  s1 = fg ? s0 : s_new;
}

// Pass C: per sample update; fs[i] is 0xFF where the sample's pixel is foreground, else 0. Sixteen samples
// per step in 16-bit lanes: |I - B| and the steps are computed as magnitudes with a sign (the
// background never leaves [0, 0xFF00]: each step is at most the distance to I, so no clamp), the
// tail with the same formula in int.
template <int N>
inline __attribute__((always_inline)) void update_impl(const std::uint8_t* __restrict in, std::uint16_t* __restrict bg, std::uint16_t* __restrict sp,
                       std::uint8_t* __restrict bg8, const std::uint8_t* __restrict fs, int n, int sb, int sf) {
  typedef typename Lanes<N>::U16 VecU16;
  typedef typename Lanes<N>::U8 VecU8;
  typedef typename Lanes<N>::S8 VecS8;
  typedef typename Lanes<N>::S16 VecS16;
  int i = 0;
  for (; i + N <= n; i += N) {
    VecU8 in8, fs8, b8;
    VecU16 b0, s0;
    std::memcpy(&in8, in + i, sizeof in8);
    std::memcpy(&fs8, fs + i, sizeof fs8);
    std::memcpy(&b0, bg + i, sizeof b0);
    std::memcpy(&s0, sp + i, sizeof s0);
    const VecU16 a = __builtin_convertvector(in8, VecU16) << 8;
    // fs is 0 or 0xFF (the mask's labels): sign extension makes the lane mask.
    const VecU16 fg = reinterpret_cast<VecU16>(__builtin_convertvector(reinterpret_cast<VecS8>(fs8), VecS16));
    VecU16 b, s1;
    update_vec<N>(a, b0, s0, fg, sb, sf, b, s1);
    b8 = __builtin_convertvector((b + 128) >> 8, VecU8);
    std::memcpy(bg + i, &b, sizeof b);
    std::memcpy(sp + i, &s1, sizeof s1);
    std::memcpy(bg8 + i, &b8, sizeof b8);
  }
  const int hb = (1 << sb) >> 1, hf = (1 << sf) >> 1;
  for (; i < n; ++i) {
    const int diff = (in[i] << 8) - bg[i];
    const int step = fs[i] ? (diff + hf) >> sf : (diff + hb) >> sb;
    const int b = std::clamp(bg[i] + step, 0, 0xFF00);
    bg[i] = static_cast<std::uint16_t>(b);
    bg8[i] = static_cast<std::uint8_t>((b + 128) >> 8);
    const int ad = std::abs(diff);
    const int s = sp[i];
    sp[i] = static_cast<std::uint16_t>(fs[i] ? s : s + ((ad - s) >> sb));
  }
}
HC_VEC void update_row(const std::uint8_t* __restrict in, std::uint16_t* __restrict bg, std::uint16_t* __restrict sp,
                       std::uint8_t* __restrict bg8, const std::uint8_t* __restrict fs, int n, int sb, int sf) {
  update_impl<16>(in, bg, sp, bg8, fs, n, sb, sf);
}
#if HC_HAVE_V4
HC_V4 void update_row_v4(const std::uint8_t* __restrict in, std::uint16_t* __restrict bg, std::uint16_t* __restrict sp,
                         std::uint8_t* __restrict bg8, const std::uint8_t* __restrict fs, int n, int sb, int sf) {
  update_impl<32>(in, bg, sp, bg8, fs, n, sb, sf);
}
#endif

#if HC_HAVE_V4
// Passes A, B and C at once for three channels, 32 pixels (96 samples, three 32-lane vectors) per
// step: the pixel's "any channel exceeds" and its expansion back to the samples are fixed lane
// permutations (one or two vpermt2w each) instead of passes over byte arrays, and |I - B| and the
// loads are shared by the test and the update. Same arithmetic (exceeds, update_vec) as the passes.
// Returns the foreground pixels among the first px_done = (w / 32) * 32; the caller does the rest.
constexpr int kFusedPx = 32;
typedef Lanes<kFusedPx>::U16 FusedU16;
typedef Lanes<kFusedPx>::S16 FusedS16;
// Lane p of the result is sample 3 p + C of the three vectors e0 | e1 | e2 (two-source permutes).
constexpr int pick01(int p, int c) { return 3 * p + c < 64 ? 3 * p + c : 0; }
constexpr int pick2(int p, int c) { return 3 * p + c < 64 ? p : 32 + (3 * p + c - 64); }
template <int C, std::size_t... P>
inline __attribute__((always_inline)) FusedS16 channel_lanes(FusedS16 e0, FusedS16 e1, FusedS16 e2, std::index_sequence<P...>) {
  const FusedS16 t = __builtin_shufflevector(e0, e1, pick01(P, C)...);
  return __builtin_shufflevector(t, e2, pick2(P, C)...);
}
// Sample lane i of vector J (sample 32 J + i) takes its pixel's flag, lane (32 J + i) / 3 of f.
template <int J, std::size_t... I>
inline __attribute__((always_inline)) FusedS16 sample_lanes(FusedS16 f, std::index_sequence<I...>) {
  return __builtin_shufflevector(f, f, (kFusedPx * J + static_cast<int>(I)) / 3 ...);
}
HC_V4 std::uint32_t classify_update_row3_v4(const std::uint8_t* __restrict in, std::uint16_t* __restrict bg,
                                            std::uint16_t* __restrict sp, std::uint8_t* __restrict bg8,
                                            std::uint8_t* __restrict mask, int w, int min_thr_q8, int k, int sb, int sf) {
  typedef Lanes<kFusedPx>::U8 VecU8;
  typedef Lanes<kFusedPx>::S8 VecS8;
  const std::uint16_t sp_max16 = static_cast<std::uint16_t>(k == 0 ? 0xFFFF : 0xFFFF / k);
  const ExceedConsts<kFusedPx> ec{FusedU16{} + static_cast<std::uint16_t>(k),
                                  FusedU16{} + static_cast<std::uint16_t>(min_thr_q8), FusedU16{} + sp_max16,
                                  FusedU16{} + std::uint16_t{0xFFFF}};
  constexpr auto kPx = std::make_index_sequence<kFusedPx>{};
  std::uint32_t count = 0;
  for (int x = 0; x + kFusedPx <= w; x += kFusedPx) {
    const int i0 = 3 * x;
    FusedU16 a[3], b0[3], s0[3];
    FusedS16 e[3];
    for (int j = 0; j < 3; ++j) {
      VecU8 in8;
      std::memcpy(&in8, in + i0 + kFusedPx * j, sizeof in8);
      std::memcpy(&b0[j], bg + i0 + kFusedPx * j, sizeof b0[j]);
      std::memcpy(&s0[j], sp + i0 + kFusedPx * j, sizeof s0[j]);
      a[j] = __builtin_convertvector(in8, FusedU16) << 8;
      e[j] = reinterpret_cast<FusedS16>(exceeds(a[j], b0[j], s0[j], ec));
    }
    // Pixel x + p is foreground when any of its samples 3 p .. 3 p + 2 is.
    const FusedS16 f = channel_lanes<0>(e[0], e[1], e[2], kPx) | channel_lanes<1>(e[0], e[1], e[2], kPx) |
                       channel_lanes<2>(e[0], e[1], e[2], kPx);
    const VecU8 m8 = reinterpret_cast<VecU8>(__builtin_convertvector(f, VecS8));  // 0xFF = kLabelForeground
    std::memcpy(mask + x, &m8, sizeof m8);
    std::uint64_t q[4];
    std::memcpy(q, &m8, sizeof q);
    count += static_cast<std::uint32_t>(
        (std::popcount(q[0]) + std::popcount(q[1]) + std::popcount(q[2]) + std::popcount(q[3])) / 8);
    const FusedS16 fs[3] = {sample_lanes<0>(f, kPx), sample_lanes<1>(f, kPx), sample_lanes<2>(f, kPx)};
    for (int j = 0; j < 3; ++j) {
      FusedU16 b, s1;
      update_vec<kFusedPx>(a[j], b0[j], s0[j], reinterpret_cast<FusedU16>(fs[j]), sb, sf, b, s1);
      const VecU8 b8 = __builtin_convertvector((b + 128) >> 8, VecU8);
      std::memcpy(bg + i0 + kFusedPx * j, &b, sizeof b);
      std::memcpy(sp + i0 + kFusedPx * j, &s1, sizeof s1);
      std::memcpy(bg8 + i0 + kFusedPx * j, &b8, sizeof b8);
    }
  }
  return count;
}
#endif

// Pass B: a pixel is foreground when any channel is (mask 255); returns the row's foreground pixels.
// With three channels the loads are a stride-3 group: still vectorised (shuffles), no branches.
HC_VEC int combine_row3(const std::uint8_t* __restrict f, std::uint8_t* __restrict mask, int w) {
  int count = 0;
  for (int x = 0; x < w; ++x) {
    const int pf = f[3 * x] | f[3 * x + 1] | f[3 * x + 2];
    mask[x] = pf ? kLabelForeground : kLabelBackground;
    count += pf;
  }
  return count;
}
HC_VEC int combine_row1(const std::uint8_t* __restrict f, std::uint8_t* __restrict mask, int w) {
  int count = 0;
  for (int x = 0; x < w; ++x) {
    mask[x] = f[x] ? kLabelForeground : kLabelBackground;
    count += f[x];
  }
  return count;
}
// The pixel's class for each of its three samples (the mask's 0 / 0xFF).
HC_VEC void expand_row3(const std::uint8_t* __restrict mask, std::uint8_t* __restrict fs, int w) {
  for (int x = 0; x < w; ++x) {
    fs[3 * x] = mask[x];
    fs[3 * x + 1] = mask[x];
    fs[3 * x + 2] = mask[x];
  }
}

}  // namespace

void BackgroundModel::apply(ImageView<const std::uint8_t> frame, ImageView<std::uint8_t> fg_mask) {
  State& s = *s_;
  if (!frame.valid() || frame.width != s.w || frame.height != s.h || frame.channels != s.c || !fg_mask.valid() ||
      fg_mask.width != s.w || fg_mask.height != s.h)
    return;
  const int rowlen = s.w * s.c;
  const BackgroundParams& p = s.p;
  if (s.learning) {
    const bool first = !s.seeded;
    s.seeded = true;
    // The median's step shrinks linearly over the learning period: big steps clear whatever the
    // seed frame held (people), small steps at the end keep late walkers from sticking.
    const int step_q8 = std::max(kMinLearnStep_q8, (p.learn_step << 8) * (p.learn_frames - s.frames_learned) /
                                                       p.learn_frames);
    for (int y = 0; y < s.h; ++y) {
      const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(y) * rowlen;
      const std::ptrdiff_t px = static_cast<std::ptrdiff_t>(y) * s.w;
      learn_row(frame.row(y), s.bg_q8.get() + off, s.sp_q8.get() + off, s.bg8.get() + off, s.alt.get() + off,
                s.count_bg.get() + px, s.count_alt.get() + px, s.w, s.c, first, step_q8, vote_match_q8(p));
      std::memset(fg_mask.row(y), kLabelBackground, static_cast<std::size_t>(s.w));
    }
    s.fg_px = 0;
    if (++s.frames_learned >= p.learn_frames) {
      s.learning = false;
      s.settle_left = p.learn_frames;
      // Which rows have weak pixels: settling skips the others (a scene learnt empty costs nothing).
      const int weak = settle_weak_votes(p);
      for (int y = 0; y < s.h; ++y) {
        const std::uint8_t* cb = s.count_bg.get() + static_cast<std::ptrdiff_t>(y) * s.w;
        s.row_weak[y] = std::any_of(cb, cb + s.w, [weak](std::uint8_t v) { return v < weak; }) ? 1 : 0;
      }
    }
    return;
  }
  // The 512-bit kernels where the CPU has them (same output: integer lanes).
  auto* exceed = exceed_row;
  auto* update = update_row;
#if HC_HAVE_V4
  if (s.v4) exceed = exceed_row_v4, update = update_row_v4;
#endif
  std::uint8_t* f = s.exceed.get();
  std::uint8_t* fs = s.pixel_fg.get();
  // Classification alone, every row by the plain passes: the frame of a gain step, once more with the
  // scaled model (rare; not per frame).
  const auto classify_only = [&]() {
    std::uint32_t n = 0;
    for (int y = 0; y < s.h; ++y) {
      const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(y) * rowlen;
      exceed(frame.row(y), s.bg_q8.get() + off, s.sp_q8.get() + off, f, rowlen, p.min_threshold << 8, p.k_sigma_q4);
      n += static_cast<std::uint32_t>(s.c == 3 ? combine_row3(f, fg_mask.row(y), s.w) : combine_row1(f, fg_mask.row(y), s.w));
    }
    return n;
  };
  std::uint32_t count = 0;
  // Three channels, a whole k, on x86-64-v4: the fused kernel, then the passes for the rest of the row.
  const bool fused = HC_HAVE_V4 && s.v4 && s.c == 3 && p.k_sigma_q4 % 16 == 0;
  const int fused_px = fused ? s.w / 32 * 32 : 0;
  for (int y = 0; y < s.h; ++y) {
    std::ptrdiff_t off = static_cast<std::ptrdiff_t>(y) * rowlen;
    const std::uint8_t* in = frame.row(y);
    std::uint8_t* mask = fg_mask.row(y);
#if HC_HAVE_V4
    if (fused_px > 0) {
      count += classify_update_row3_v4(in, s.bg_q8.get() + off, s.sp_q8.get() + off, s.bg8.get() + off, mask, s.w,
                                       p.min_threshold << 8, p.k_sigma_q4 / 16, p.rate_shift_bg, p.rate_shift_fg);
      if (fused_px == s.w) continue;
      in += 3 * fused_px;
      mask += fused_px;
      off += 3 * fused_px;
    }
#endif
    const int w_rest = s.w - fused_px, n_rest = w_rest * s.c;
    exceed(in, s.bg_q8.get() + off, s.sp_q8.get() + off, f, n_rest, p.min_threshold << 8, p.k_sigma_q4);
    if (s.c == 3) {
      count += static_cast<std::uint32_t>(combine_row3(f, mask, w_rest));
      expand_row3(mask, fs, w_rest);
    } else {
      count += static_cast<std::uint32_t>(combine_row1(f, mask, w_rest));
    }
    update(in, s.bg_q8.get() + off, s.sp_q8.get() + off, s.bg8.get() + off, s.c == 3 ? fs : mask, n_rest,
           p.rate_shift_bg, p.rate_shift_fg);
  }
  s.fg_px = count;
  // A global change (gain step, lights switched): most pixels foreground at once. A gain step is
  // recognised in its first frame (the scaled model explains the frame) and this frame is classified
  // again with the scaled model; anything else must last global_change_frames frames, then relearns.
  // Until then the frame's mask is cleared: a frame that is mostly "foreground" shows no people,
  // only the change (left in, it starts dozens of false tracks).
  const std::uint64_t npx = static_cast<std::uint64_t>(s.w) * s.h;
  if (p.global_change_frames > 0 && static_cast<std::uint64_t>(count) * 100 > npx * p.global_change_pct) {
    if (rescale_gain(frame)) {
      ++s.global_changes;
      s.global_run = 0;
      s.fg_px = classify_only();
      s.settle_left = 0;  // the challengers were not scaled
      return;
    }
    if (++s.global_run >= p.global_change_frames) {
      ++s.global_changes;
      relearn();
    }
    for (int y = 0; y < s.h; ++y) std::memset(fg_mask.row(y), kLabelBackground, static_cast<std::size_t>(s.w));
    s.fg_px = 0;
  } else {
    s.global_run = 0;
    if (s.settle_left > 0) {
      --s.settle_left;
      for (int y = 0; y < s.h; ++y) {
        if (!s.row_weak[y]) continue;
        const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(y) * rowlen, px = static_cast<std::ptrdiff_t>(y) * s.w;
        settle_row(frame.row(y), s.bg_q8.get() + off, s.sp_q8.get() + off, s.bg8.get() + off, s.alt.get() + off,
                   s.count_bg.get() + px, s.count_alt.get() + px, s.w, s.c, settle_weak_votes(p),
                   vote_match_q8(p));
      }
    }
  }
}

// A camera gain or exposure step multiplies every pixel by about the same factor per channel. Its
// estimate is the median of frame / background over a 1-in-16 sample (people are a minority of
// pixels); the model is scaled by it (spread too) when the scaled model explains the frame, i.e.
// when most sampled pixels are then background again. Rare event: cost is not per frame.
bool BackgroundModel::rescale_gain(ImageView<const std::uint8_t> frame) {
  State& s = *s_;
  const BackgroundParams& p = s.p;
  constexpr int kBins = 512;  // ratio in 1/64, 0 .. 8
  std::uint32_t hist[kBins];
  std::int32_t gain_q6[3] = {64, 64, 64};
  const int rowlen = s.w * s.c;
  for (int ch = 0; ch < s.c; ++ch) {
    for (auto& b : hist) b = 0;
    std::uint32_t n = 0;
    for (int y = 0; y < s.h; y += 4) {
      const std::uint8_t* in = frame.row(y);
      const std::uint8_t* bg = s.bg8.get() + static_cast<std::ptrdiff_t>(y) * rowlen;
      for (int x = 0; x < s.w; x += 4) {
        const int b = bg[x * s.c + ch], v = in[x * s.c + ch];
        if (b < 16 || v >= 250) continue;  // too dark to divide, or saturated
        ++hist[std::min(kBins - 1, v * 64 / b)];
        ++n;
      }
    }
    if (n < 64) return false;
    std::uint32_t acc = 0;
    int med = 0;
    while (med < kBins - 1 && (acc += hist[med]) * 2 < n) ++med;
    if (med < 16 || med > 4 * 64) return false;  // beyond 4x either way: not a gain step
    gain_q6[ch] = med;
  }
  // Would the scaled model explain the frame?
  std::uint32_t sampled = 0, still_fg = 0;
  for (int y = 0; y < s.h; y += 4) {
    const std::uint8_t* in = frame.row(y);
    const std::uint16_t* bq = s.bg_q8.get() + static_cast<std::ptrdiff_t>(y) * rowlen;
    const std::uint16_t* sq = s.sp_q8.get() + static_cast<std::ptrdiff_t>(y) * rowlen;
    for (int x = 0; x < s.w; x += 4) {
      bool fg = false;
      for (int ch = 0; ch < s.c; ++ch) {  // the classification apply() would make with the scaled model
        const int i = x * s.c + ch;
        const std::int32_t want_q8 = std::min<std::int32_t>(255 * 256, bq[i] * gain_q6[ch] / 64);
        const std::int32_t thr_q8 = std::max<std::int32_t>(p.min_threshold << 8, sq[i] * gain_q6[ch] / 64 * p.k_sigma_q4 / 16);
        fg = fg || std::abs(in[i] * 256 - want_q8) > thr_q8;
      }
      still_fg += fg;
      ++sampled;
    }
  }
  // People and noise leave a few percent; a changed scene (or an offset, not a gain) leaves many.
  if (static_cast<std::uint64_t>(still_fg) * 100 > static_cast<std::uint64_t>(sampled) * 10) return false;
  for (int y = 0; y < s.h; ++y) {
    const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(y) * rowlen;
    std::uint16_t* bq = s.bg_q8.get() + off;
    std::uint16_t* sq = s.sp_q8.get() + off;
    std::uint8_t* b8 = s.bg8.get() + off;
    for (int i = 0; i < rowlen; ++i) {
      const std::int32_t g = gain_q6[i % s.c];
      bq[i] = static_cast<std::uint16_t>(std::min<std::int32_t>(255 * 256, bq[i] * g / 64));
      sq[i] = static_cast<std::uint16_t>(std::min<std::int32_t>(65535, sq[i] * g / 64));
      b8[i] = static_cast<std::uint8_t>((bq[i] + 128) >> 8 > 255 ? 255 : (bq[i] + 128) >> 8);
    }
  }
  ++s.gain_rescales;
  return true;
}

ImageView<const std::uint8_t> BackgroundModel::background() const {
  if (!s_) return {};
  return {s_->bg8.get(), s_->w, s_->h, s_->w * s_->c, s_->c};
}

std::uint32_t BackgroundModel::absorb(ImageView<const std::uint8_t> frame, ImageView<const std::uint8_t> fg_mask,
                                      int x0, int y0, int x1, int y1, ImageView<const std::uint8_t> only) {
  if (!s_ || s_->learning || !frame.valid() || frame.width != s_->w || frame.height != s_->h ||
      frame.channels != s_->c || !fg_mask.valid() || fg_mask.width != s_->w || fg_mask.height != s_->h)
    return 0;
  const bool select = only.valid() && only.width == s_->w && only.height == s_->h;
  State& s = *s_;
  x0 = std::max(0, x0), y0 = std::max(0, y0), x1 = std::min(s.w - 1, x1), y1 = std::min(s.h - 1, y1);
  std::uint32_t n = 0;
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* in = frame.row(y);
    const std::uint8_t* m = fg_mask.row(y);
    const std::uint8_t* sel = select ? only.row(y) : nullptr;
    const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(y) * s.w * s.c;
    for (int x = x0; x <= x1; ++x) {
      if (m[x] == kLabelBackground || (sel && sel[x] == 0)) continue;
      ++n;
      for (int c = 0; c < s.c; ++c) {
        const std::ptrdiff_t i = off + x * s.c + c;
        s.bg_q8[i] = static_cast<std::uint16_t>(in[x * s.c + c] << 8);
        s.bg8[i] = in[x * s.c + c];
      }
    }
  }
  return n;
}

// Relearning reseeds from the next frame, then runs the running median again.
void BackgroundModel::relearn() {
  if (!s_) return;
  s_->learning = true;
  s_->seeded = false;
  s_->frames_learned = 0;
  s_->settle_left = 0;
  s_->global_run = 0;
}

bool BackgroundModel::learning() const { return s_ ? s_->learning : true; }
std::uint32_t BackgroundModel::global_changes() const { return s_ ? s_->global_changes : 0; }
std::uint32_t BackgroundModel::gain_rescales() const { return s_ ? s_->gain_rescales : 0; }
std::uint32_t BackgroundModel::foreground_px() const { return s_ ? s_->fg_px : 0; }

}  // namespace hc::fw
