// firmware/src/color.cpp — colour to grey conversion for the stereo stage (integer BT.601).
#pragma GCC optimize("O3")
#include <cstring>

#include "firmware/stereo.hpp"

namespace hc::fw {

void to_gray(ImageView<const std::uint8_t> in, ImageView<std::uint8_t> gray) {
  if (!in.valid() || !gray.valid() || in.width != gray.width || in.height != gray.height) return;
  for (int y = 0; y < in.height; ++y) {
    const std::uint8_t* __restrict s = in.row(y);
    std::uint8_t* __restrict g = gray.row(y);
    if (in.channels == 1) {
      std::memcpy(g, s, static_cast<std::size_t>(in.width));
    } else if (in.channels >= 3) {
      const int c = in.channels;
      // BT.601: 0.299 R + 0.587 G + 0.114 B in 1/256 (77 + 150 + 29 = 256), rounded.
      for (int x = 0; x < in.width; ++x)
        g[x] = static_cast<std::uint8_t>((77 * s[c * x] + 150 * s[c * x + 1] + 29 * s[c * x + 2] + 128) >> 8);
    }
  }
}

}  // namespace hc::fw
