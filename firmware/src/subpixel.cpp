// firmware/src/subpixel.cpp — equiangular sub-pixel fit on SAD costs at the census winner and its neighbours.
#pragma GCC optimize("O3")
#include "firmware/subpixel.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>

#include "firmware/front_vec.hpp"

namespace hc::fw {

namespace {
// Candidate flags (1 byte each) of the n pixels at out: a disparity, within band_q4 of a non-zero
// near value when `nr` is given, and a right window at D + 1 inside the image (D <= i + d_limit for
// pixel i). Branch-free (vectorises).
HC_VEC void candidates(const std::uint16_t* __restrict out, const std::uint16_t* __restrict nr,
                       std::uint8_t* __restrict c, int n, int d_limit, int band_q4) {
  if (nr) {
    for (int x = 0; x < n; ++x) {
      const int o = out[x], n = nr[x], diff = o - n;
      c[x] = static_cast<std::uint8_t>((o != 0) & (n != 0) & (diff <= band_q4) & (-diff <= band_q4) &
                                       (((o + 8) >> 4) <= x + d_limit));
    }
  } else {
    for (int x = 0; x < n; ++x) {
      const int o = out[x];
      c[x] = static_cast<std::uint8_t>((o != 0) & (((o + 8) >> 4) <= x + d_limit));
    }
  }
}
}  // namespace

void refine_subpixel(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                     ImageView<std::uint16_t> disparity_q4, const SubpixelParams& p,
                     ImageView<const std::uint16_t> near_q4, int band_q4) {
  if (!p.enabled || !left.valid() || !right.valid() || !disparity_q4.valid()) return;
  const bool only_near = near_q4.valid() && near_q4.width == disparity_q4.width && near_q4.height == disparity_q4.height;
  const int r = std::clamp(p.radius, 1, 3);
  const int w = left.width, h = left.height;
  constexpr int kChunk = 512;                    // pixels whose candidate flags are found at once
  std::uint8_t cand[kChunk + 8];                 // their flags, zero-padded to whole 8-byte words
  for (int y = r; y < h - r; ++y) {
    std::uint16_t* out = disparity_q4.row(y);
    const std::uint16_t* nr = only_near ? near_q4.row(y) : nullptr;
    int lo = r, hi = w - r - 1;  // the row's extent of disparities (most rows are empty)
    nonzero_extent(out, lo, hi);
    for (int c0 = lo; c0 <= hi; c0 += kChunk) {
      const int c1 = std::min(hi, c0 + kChunk - 1);
      candidates(out + c0, nr ? nr + c0 : nullptr, cand, c1 - c0 + 1, c0 - r - 1, band_q4);
      std::memset(cand + (c1 - c0) + 1, 0, 8);
      for (int xw = 0; xw <= c1 - c0; xw += 8) {  // eight flags per word; each pixel reads only itself
        std::uint64_t word;
        std::memcpy(&word, cand + xw, sizeof word);
        for (; word != 0; word &= word - 1) {
          const int x = c0 + xw + (std::countr_zero(word) >> 3);
          const int D = (out[x] + 8) >> 4;
          std::int32_t s[3] = {0, 0, 0};    // SAD at D - 1, D, D + 1
          for (int j = -r; j <= r; ++j) {
            const std::uint8_t* L = left.row(y + j) + x;
            const std::uint8_t* R = right.row(y + j) + x - D;
            for (int i = -r; i <= r; ++i) {
              const int l = L[i];
              s[0] += std::abs(l - R[i + 1]);
              s[1] += std::abs(l - R[i]);
              s[2] += std::abs(l - R[i - 1]);
            }
          }
          if (s[1] > s[0] || s[1] > s[2]) continue;  // SAD disagrees with census: keep the census value
          const int den = std::max(s[0] - s[1], s[2] - s[1]);
          if (den <= 0) continue;
          // offset = (s- - s+) / (2 max(s- - s0, s+ - s0)) px; in 1/16: 8 (s- - s+) / den, rounded.
          const int num = 8 * (s[0] - s[2]);
          const int off = std::clamp((num + (num >= 0 ? den / 2 : -den / 2)) / den, -8, 8);
          out[x] = static_cast<std::uint16_t>(std::max(1, D * 16 + off));
        }
      }
    }
  }
}

}  // namespace hc::fw
