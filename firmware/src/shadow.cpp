// firmware/src/shadow.cpp — Eq. (1) cast-shadow test in integer arithmetic (see shadow.hpp, docs/vision.md).
#pragma GCC optimize("O3")
#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>

#include "firmware/capacity.hpp"
#include "firmware/front_vec.hpp"
#include "firmware/mask_scan.hpp"
#include "firmware/shadow.hpp"

namespace hc::fw {

namespace {
constexpr std::uint16_t kNoRatio = 0xFFFF;  // ratio map: pixel is not foreground
constexpr std::uint16_t kThetaInf = 0xFFFF; // theta = infinity (outside the cone / not foreground)
constexpr int kMaxSum = 3 * 255;
constexpr int kPsiGain = 4;
constexpr int kLambdaGain = 8;
constexpr int kTermCap_q8 = 4 * 256;        // Psi, Lambda saturate here

// Calls f(x) for each x in [lo, hi] whose label is kLabelForeground, skipping eight labels at a
// time where none is; the labels of a word are read before f runs (f may relabel x).
template <typename F>
void for_each_foreground(const std::uint8_t* lab, int lo, int hi, F&& f) {
  int x = lo;
  for (; x + 8 <= hi + 1; x += 8)
    for (unsigned b = foreground_bits8(load_word(lab + x)); b != 0; b &= b - 1) f(x + __builtin_ctz(b));
  for (; x <= hi; ++x)
    if (lab[x] == kLabelForeground) f(x);
}

// The pixels Eq. (1) evaluates: foreground with a luminance ratio in [min_r, max_r) (cand[x] = 1);
// th[x] = kThetaInf everywhere else (not foreground, or outside the cone). Branch-free: vectorises.
HC_VEC void theta_inf_outside(const std::uint8_t* __restrict lab, const std::uint16_t* __restrict rat,
                              std::uint16_t* __restrict th, std::uint8_t* __restrict cand, int n, int min_r, int max_r) {
  for (int x = 0; x < n; ++x) {
    const int r = rat[x];
    const bool c = (lab[x] == kLabelForeground) & (r >= min_r) & (r < max_r);
    th[x] = c ? th[x] : kThetaInf;
    cand[x] = c;
  }
}
// Luminance ratio of a 3-channel row's pixels [0, n) (rat[x]; kNoRatio where not foreground, the
// caller's fill left it there), branch-free in blocks of 16 pixels, blocks without foreground
// skipped: the same value as the per-pixel formula in apply().
HC_VEC void ratio_row3(const std::uint8_t* __restrict lab, const std::uint8_t* __restrict in,
                       const std::uint8_t* __restrict bg, const std::uint32_t* __restrict recip,
                       std::uint16_t* __restrict rat, int n) {
  constexpr int kBlock = 16;
  const auto one = [&](int x) {
    const std::uint32_t si = in[3 * x] + in[3 * x + 1] + in[3 * x + 2];
    const std::uint32_t sb = bg[3 * x] + bg[3 * x + 1] + bg[3 * x + 2];
    const std::uint32_t q = std::min<std::uint32_t>((si * recip[sb] + 128) >> 8, 0xFFFEu);
    const std::uint16_t r = static_cast<std::uint16_t>(sb == 0 ? 0xFFFEu : q);
    rat[x] = lab[x] == kLabelForeground ? r : kNoRatio;
  };
  int x = 0;
  for (; x + kBlock <= n; x += kBlock) {
    if (!word_has_foreground(load_word(lab + x)) && !word_has_foreground(load_word(lab + x + 8))) continue;
    for (int i = 0; i < kBlock; ++i) one(x + i);
  }
  for (; x < n; ++x) one(x);
}
}  // namespace

struct ShadowDetector::State {
  int w = 0, h = 0, c = 0;
  ShadowParams p;
  int min_ratio_q8 = 0;
  std::uint32_t recip_q16[kMaxSum + 1] = {};       // 65536 / s, s >= 1
  std::unique_ptr<std::uint16_t[]> ratio_q8;       // w x h, kNoRatio where not foreground
  std::unique_ptr<std::uint16_t[]> theta_q8;       // w x h, previous theta, kThetaInf = infinity
  std::unique_ptr<std::int16_t[]> fg_lo, fg_hi;    // h: x extent of the row's foreground this frame
  std::unique_ptr<bool[]> theta_all_inf;           // h: the row's theta is infinite everywhere
  std::unique_ptr<std::uint8_t[]> cand;            // w + 8: one row's Eq. (1) pixels (theta_inf_outside)
};

ShadowDetector::ShadowDetector() = default;
ShadowDetector::~ShadowDetector() = default;
ShadowDetector::ShadowDetector(ShadowDetector&&) noexcept = default;
ShadowDetector& ShadowDetector::operator=(ShadowDetector&&) noexcept = default;

bool ShadowDetector::init(int width, int height, int channels, const ShadowParams& p) {
  if (width <= 0 || height <= 0 || width > hc::cap::kMaxWidth || height > hc::cap::kMaxHeight) return false;
  if (channels != 1 && channels != 3) return false;
  if (p.alpha_q8 < 0 || p.beta_q8 < 0 || p.alpha_q8 + p.beta_q8 <= 0 || p.alpha_q8 + p.beta_q8 > 256) return false;
  if (p.gamma_q8 <= 256 || p.gamma_q8 > 256 * 256 || p.threshold_q8 < 0 || p.max_ratio_q8 < 1 || p.max_ratio_q8 > 1024)
    return false;
  auto s = std::unique_ptr<State>(new (std::nothrow) State);
  if (!s) return false;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  s->ratio_q8.reset(new (std::nothrow) std::uint16_t[n]);
  s->theta_q8.reset(new (std::nothrow) std::uint16_t[n]);
  s->fg_lo.reset(new (std::nothrow) std::int16_t[height]);
  s->fg_hi.reset(new (std::nothrow) std::int16_t[height]);
  s->theta_all_inf.reset(new (std::nothrow) bool[height]);
  s->cand.reset(new (std::nothrow) std::uint8_t[static_cast<std::size_t>(width) + 8]());
  if (!s->ratio_q8 || !s->theta_q8 || !s->fg_lo || !s->fg_hi || !s->theta_all_inf || !s->cand) return false;
  std::fill(s->theta_q8.get(), s->theta_q8.get() + n, kThetaInf);
  std::fill(s->theta_all_inf.get(), s->theta_all_inf.get() + height, true);
  for (int i = 1; i <= kMaxSum; ++i) s->recip_q16[i] = 65536u / static_cast<std::uint32_t>(i);
  s->w = width;
  s->h = height;
  s->c = channels;
  s->p = p;
  s->min_ratio_q8 = (256 * 256 + p.gamma_q8 - 1) / p.gamma_q8;
  s_ = std::move(s);
  return true;
}

void ShadowDetector::apply(ImageView<const std::uint8_t> frame, ImageView<const std::uint8_t> background,
                           ImageView<std::uint8_t> labels) {
  State& s = *s_;
  if (!s.p.enabled) return;
  if (!frame.valid() || !background.valid() || !labels.valid() || frame.width != s.w || frame.height != s.h ||
      frame.channels != s.c || background.width != s.w || background.height != s.h || background.channels != s.c ||
      labels.width != s.w || labels.height != s.h)
    return;
  const int w = s.w, h = s.h, C = s.c;
  const std::uint32_t* recip = s.recip_q16;

  // Pass 1 (row y): luminance ratio of every foreground pixel (needed for its neighbours' Psi),
  // kNoRatio elsewhere. It runs one row ahead of pass 2, so the rows pass 2 reads are in cache.
  const auto ratio_row = [&](int y) {
    const std::uint8_t* __restrict lab = labels.row(y);
    const std::uint8_t* __restrict in = frame.row(y);
    const std::uint8_t* __restrict bg = background.row(y);
    std::uint16_t* __restrict rat = s.ratio_q8.get() + static_cast<std::ptrdiff_t>(y) * w;
    const int lo = first_foreground(lab, 0, w - 1), hi = last_foreground(lab, lo, w - 1);
    s.fg_lo[y] = static_cast<std::int16_t>(lo);
    s.fg_hi[y] = static_cast<std::int16_t>(hi);
    std::fill(rat, rat + w, kNoRatio);
    if (y + 1 < h) {  // the next row's samples are read next: fetch them while this row computes
      const std::uint8_t* in1 = frame.row(y + 1);
      const std::uint8_t* bg1 = background.row(y + 1);
      for (int i = 0; i < w * C; i += 64) {
        __builtin_prefetch(in1 + i);
        __builtin_prefetch(bg1 + i);
      }
    }
    if (hi < lo) return;
    const auto ratio = [&](int si, int sb) {
      const std::uint32_t r = sb == 0 ? 0xFFFEu : std::min<std::uint32_t>((si * recip[sb] + 128) >> 8, 0xFFFEu);
      return static_cast<std::uint16_t>(r);
    };
    if (C == 3)
      ratio_row3(lab + lo, in + 3 * lo, bg + 3 * lo, recip, rat + lo, hi - lo + 1);
    else
      for_each_foreground(lab, lo, hi, [&](int x) { rat[x] = ratio(in[x], bg[x]); });
  };

  // Pass 2 (row y): Eq. (1) at each foreground pixel.
  const ShadowParams& p = s.p;
  const int ab = p.alpha_q8 + p.beta_q8;
  const int keep = 256 - ab;
  const auto eq1_row = [&](int y) {
    std::uint8_t* __restrict lab = labels.row(y);
    const std::uint8_t* __restrict in = frame.row(y);
    const std::uint8_t* __restrict bg = background.row(y);
    const std::uint16_t* rat = s.ratio_q8.get() + static_cast<std::ptrdiff_t>(y) * w;
    std::uint16_t* __restrict th = s.theta_q8.get() + static_cast<std::ptrdiff_t>(y) * w;
    const int lo = s.fg_lo[y], hi = s.fg_hi[y];
    if (hi < lo) {  // no foreground: theta is infinite on the whole row
      if (!s.theta_all_inf[y]) std::fill(th, th + w, kThetaInf);
      s.theta_all_inf[y] = true;
      return;
    }
    s.theta_all_inf[y] = false;
    std::fill(th, th + lo, kThetaInf);
    std::fill(th + hi + 1, th + w, kThetaInf);
    std::uint8_t* cand = s.cand.get();
    theta_inf_outside(lab + lo, rat + lo, th + lo, cand + lo, hi - lo + 1, s.min_ratio_q8, p.max_ratio_q8);
    std::memset(cand + hi + 1, 0, 8);
    const bool inner_row = y > 0 && y < h - 1;
    const auto eq1 = [&](int x) {
      const int r = rat[x];
      // Psi: ratio constancy among foreground neighbours.
      int sum = 0, n = 0;
      if (inner_row && x > 0 && x < w - 1) {
        const auto add = [&](int v) {
          const int valid = v != kNoRatio;
          sum += valid ? std::abs(v - r) : 0;
          n += valid;
        };
        const std::uint16_t* up = rat - w;
        const std::uint16_t* dn = rat + w;
        add(up[x - 1]);
        add(up[x]);
        add(up[x + 1]);
        add(rat[x - 1]);
        add(rat[x + 1]);
        add(dn[x - 1]);
        add(dn[x]);
        add(dn[x + 1]);
      } else {
        for (int dy = -1; dy <= 1; ++dy) {
          const int yy = y + dy;
          if (yy < 0 || yy >= h) continue;
          const std::uint16_t* rr = s.ratio_q8.get() + static_cast<std::ptrdiff_t>(yy) * w;
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx;
            if ((dx == 0 && dy == 0) || xx < 0 || xx >= w || rr[xx] == kNoRatio) continue;
            sum += std::abs(static_cast<int>(rr[xx]) - r);
            ++n;
          }
        }
      }
      const int psi = n > 0 ? std::min(kPsiGain * sum / n, kTermCap_q8) : 0;
      // Lambda: chromaticity constancy within the pixel.
      int lambda = 0;
      if (C == 3) {
        const int si = in[3 * x] + in[3 * x + 1] + in[3 * x + 2];
        const int sb = bg[3 * x] + bg[3 * x + 1] + bg[3 * x + 2];
        if (si > 0 && sb > 0) {
          int acc = 0;
          for (int c = 0; c < 3; ++c) {
            const int ni = static_cast<int>((in[3 * x + c] * recip[si]) >> 8);  // 1/256
            const int nb = static_cast<int>((bg[3 * x + c] * recip[sb]) >> 8);
            acc += std::abs(ni - nb);
          }
          lambda = std::min(kLambdaGain * acc, kTermCap_q8);
        } else {
          lambda = kTermCap_q8;
        }
      }
      const int fresh = p.alpha_q8 * psi + p.beta_q8 * lambda;  // 1/65536
      int theta;
      if (th[x] == kThetaInf)
        theta = fresh / ab;
      else
        theta = (fresh + keep * th[x] + 128) >> 8;
      theta = std::min(theta, 0xFFFE);
      th[x] = static_cast<std::uint16_t>(theta);
      if (theta < p.threshold_q8) lab[x] = kLabelShadow;
    };
    for (int xw = lo; xw <= hi; xw += 8) {  // eight flags per word (zero beyond hi)
      std::uint64_t word;
      std::memcpy(&word, cand + xw, sizeof word);
      for (; word != 0; word &= word - 1) eq1(xw + (std::countr_zero(word) >> 3));
    }
  };
  ratio_row(0);
  for (int y = 0; y < h; ++y) {
    if (y + 1 < h) ratio_row(y + 1);
    eq1_row(y);
  }
}

}  // namespace hc::fw
