// firmware/src/color.cpp — colour to grey conversion for the stereo stage (integer BT.601).
#pragma GCC optimize("O3")
#include <cstring>

#include "firmware/front_vec.hpp"
#include "firmware/stereo.hpp"

namespace hc::fw {

namespace {
// BT.601: 0.299 R + 0.587 G + 0.114 B in 1/256 (77 + 150 + 29 = 256), rounded. With 3 channels
// the channel stride is known and the loop vectorises (uint16 lanes suffice: 255 * 256 + 128 < 65536).
HC_VEC void gray_row3(const std::uint8_t* __restrict s, std::uint8_t* __restrict g, int n) {
  for (int x = 0; x < n; ++x)
    g[x] = static_cast<std::uint8_t>(
        static_cast<std::uint16_t>(77 * s[3 * x] + 150 * s[3 * x + 1] + 29 * s[3 * x + 2] + 128) >> 8);
}

void gray_row_any(const std::uint8_t* s, std::uint8_t* g, int n, int c) {
  for (int x = 0; x < n; ++x)
    g[x] = static_cast<std::uint8_t>((77 * s[c * x] + 150 * s[c * x + 1] + 29 * s[c * x + 2] + 128) >> 8);
}
}  // namespace

void to_gray(ImageView<const std::uint8_t> in, ImageView<std::uint8_t> gray) {
  if (!in.valid() || !gray.valid() || in.width != gray.width || in.height != gray.height) return;
  for (int y = 0; y < in.height; ++y) {
    const std::uint8_t* s = in.row(y);
    std::uint8_t* g = gray.row(y);
    if (in.channels == 1)
      std::memcpy(g, s, static_cast<std::size_t>(in.width));
    else if (in.channels == 3)
      gray_row3(s, g, in.width);
    else if (in.channels > 3)
      gray_row_any(s, g, in.width, in.channels);
  }
}

}  // namespace hc::fw
