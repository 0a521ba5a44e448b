// drivers/decode/decode.cpp — deinterleave, integer bilinear demosaic, YUYV/GREY side-by-side split.
#include "decode/decode.hpp"

#include <cassert>
#include <cstring>

namespace hc::drivers::decode {

namespace {

constexpr std::uint8_t kR = 0, kG = 1, kB = 2;

// Colour at (x & 1, y & 1) for each pattern: index [y & 1][x & 1].
struct Tile {
  std::uint8_t c[2][2];
};

Tile tile_of(Bayer b) {
  switch (b) {
    case Bayer::rggb: return {{{kR, kG}, {kG, kB}}};
    case Bayer::grbg: return {{{kG, kR}, {kB, kG}}};
    case Bayer::gbrg: return {{{kG, kB}, {kR, kG}}};
    case Bayer::bggr: return {{{kB, kG}, {kG, kR}}};
    case Bayer::none: break;
  }
  return {{{kG, kG}, {kG, kG}}};
}

inline int mirror(int i, int n) {
  if (i < 0) return -i;
  if (i >= n) return 2 * n - 2 - i;
  return i;
}

inline std::uint8_t clamp_u8(int v) { return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v)); }

}  // namespace

bool parse_bayer(std::string_view t, Bayer& out) {
  auto eq = [&](const char* s) {
    if (t.size() != std::strlen(s)) return false;
    for (std::size_t i = 0; i < t.size(); ++i) {
      char c = t[i];
      if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
      if (c != s[i]) return false;
    }
    return true;
  };
  if (eq("RGGB")) out = Bayer::rggb;
  else if (eq("GRBG")) out = Bayer::grbg;
  else if (eq("GBRG")) out = Bayer::gbrg;
  else if (eq("BGGR")) out = Bayer::bggr;
  else if (eq("NONE") || eq("MONO") || eq("YYYY")) out = Bayer::none;
  else return false;
  return true;
}

const char* to_string(Bayer b) {
  switch (b) {
    case Bayer::rggb: return "RGGB";
    case Bayer::grbg: return "GRBG";
    case Bayer::gbrg: return "GBRG";
    case Bayer::bggr: return "BGGR";
    case Bayer::none: break;
  }
  return "none";
}

void deinterleave_bb2(const std::uint8_t* src, std::size_t src_stride, int w, int h, std::uint8_t* left,
                      std::size_t left_stride, std::uint8_t* right, std::size_t right_stride) {
  assert(src && left && right && w > 0 && h > 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = src + static_cast<std::size_t>(y) * src_stride;
    std::uint8_t* l = left + static_cast<std::size_t>(y) * left_stride;
    std::uint8_t* r = right + static_cast<std::size_t>(y) * right_stride;
    for (int x = 0; x < w; ++x) {
      r[x] = s[2 * x];
      l[x] = s[2 * x + 1];
    }
  }
}

void interleave_bb2(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right,
                    std::size_t right_stride, int w, int h, std::uint8_t* dst, std::size_t dst_stride) {
  assert(dst && left && right && w > 0 && h > 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* l = left + static_cast<std::size_t>(y) * left_stride;
    const std::uint8_t* r = right + static_cast<std::size_t>(y) * right_stride;
    std::uint8_t* d = dst + static_cast<std::size_t>(y) * dst_stride;
    for (int x = 0; x < w; ++x) {
      d[2 * x] = r[x];
      d[2 * x + 1] = l[x];
    }
  }
}

void demosaic_bilinear(const std::uint8_t* src, std::size_t src_stride, int w, int h, Bayer pattern,
                       std::uint8_t* rgb, std::size_t rgb_stride) {
  assert(src && rgb && w >= 2 && h >= 2);
  if (pattern == Bayer::none) {
    grey_to_rgb(src, src_stride, w, h, rgb, rgb_stride);
    return;
  }
  const Tile t = tile_of(pattern);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* up = src + static_cast<std::size_t>(mirror(y - 1, h)) * src_stride;
    const std::uint8_t* mid = src + static_cast<std::size_t>(y) * src_stride;
    const std::uint8_t* dn = src + static_cast<std::size_t>(mirror(y + 1, h)) * src_stride;
    std::uint8_t* out = rgb + static_cast<std::size_t>(y) * rgb_stride;
    for (int x = 0; x < w; ++x) {
      const int xl = x == 0 ? 1 : x - 1;
      const int xr = x == w - 1 ? w - 2 : x + 1;
      const std::uint8_t c = t.c[y & 1][x & 1];
      const int v = mid[x];
      const int cross = (up[x] + dn[x] + mid[xl] + mid[xr] + 2) >> 2;
      const int diag = (up[xl] + up[xr] + dn[xl] + dn[xr] + 2) >> 2;
      const int horiz = (mid[xl] + mid[xr] + 1) >> 1;
      const int vert = (up[x] + dn[x] + 1) >> 1;
      std::uint8_t* o = out + 3 * x;
      if (c == kR) {
        o[0] = static_cast<std::uint8_t>(v);
        o[1] = static_cast<std::uint8_t>(cross);
        o[2] = static_cast<std::uint8_t>(diag);
      } else if (c == kB) {
        o[0] = static_cast<std::uint8_t>(diag);
        o[1] = static_cast<std::uint8_t>(cross);
        o[2] = static_cast<std::uint8_t>(v);
      } else {
        // Green site: the horizontal neighbours carry the colour of this row's non-green sites.
        const bool red_row = t.c[y & 1][(x & 1) ^ 1] == kR;
        o[0] = static_cast<std::uint8_t>(red_row ? horiz : vert);
        o[1] = static_cast<std::uint8_t>(v);
        o[2] = static_cast<std::uint8_t>(red_row ? vert : horiz);
      }
    }
  }
}

void mosaic(const std::uint8_t* rgb, std::size_t rgb_stride, int w, int h, Bayer pattern, std::uint8_t* dst,
            std::size_t dst_stride) {
  assert(rgb && dst && w > 0 && h > 0);
  if (pattern == Bayer::none) {
    rgb_to_grey(rgb, rgb_stride, w, h, dst, dst_stride);
    return;
  }
  const Tile t = tile_of(pattern);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = rgb + static_cast<std::size_t>(y) * rgb_stride;
    std::uint8_t* d = dst + static_cast<std::size_t>(y) * dst_stride;
    for (int x = 0; x < w; ++x) d[x] = s[3 * x + t.c[y & 1][x & 1]];
  }
}

void rgb_to_grey(const std::uint8_t* rgb, std::size_t rgb_stride, int w, int h, std::uint8_t* grey,
                 std::size_t grey_stride) {
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = rgb + static_cast<std::size_t>(y) * rgb_stride;
    std::uint8_t* d = grey + static_cast<std::size_t>(y) * grey_stride;
    for (int x = 0; x < w; ++x) d[x] = static_cast<std::uint8_t>((77 * s[3 * x] + 150 * s[3 * x + 1] + 29 * s[3 * x + 2] + 128) >> 8);
  }
}

void grey_to_rgb(const std::uint8_t* grey, std::size_t grey_stride, int w, int h, std::uint8_t* rgb,
                 std::size_t rgb_stride) {
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = grey + static_cast<std::size_t>(y) * grey_stride;
    std::uint8_t* d = rgb + static_cast<std::size_t>(y) * rgb_stride;
    for (int x = 0; x < w; ++x) d[3 * x] = d[3 * x + 1] = d[3 * x + 2] = s[x];
  }
}

void yuyv_row_to_rgb(const std::uint8_t* s, int w, std::uint8_t* rgb) {
  assert((w & 1) == 0);
  for (int x = 0; x < w; x += 2) {
    const int u = s[2 * x + 1] - 128;
    const int v = s[2 * x + 3] - 128;
    for (int k = 0; k < 2; ++k) {
      const int c = 298 * (s[2 * x + 2 * k] - 16);
      std::uint8_t* o = rgb + 3 * (x + k);
      o[0] = clamp_u8((c + 409 * v + 128) >> 8);
      o[1] = clamp_u8((c - 100 * u - 208 * v + 128) >> 8);
      o[2] = clamp_u8((c + 516 * u + 128) >> 8);
    }
  }
}

void yuyv_row_to_grey(const std::uint8_t* s, int w, std::uint8_t* grey) {
  for (int x = 0; x < w; ++x) grey[x] = s[2 * x];
}

void split_sbs_yuyv(const std::uint8_t* src, std::size_t src_stride, int w, int h, hal::PixelFormat out, bool swap,
                    std::uint8_t* left, std::size_t left_stride, std::uint8_t* right, std::size_t right_stride) {
  assert(src && left && right && w > 0 && h > 0 && (w & 1) == 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = src + static_cast<std::size_t>(y) * src_stride;
    std::uint8_t* a = (swap ? right : left) + static_cast<std::size_t>(y) * (swap ? right_stride : left_stride);
    std::uint8_t* b = (swap ? left : right) + static_cast<std::size_t>(y) * (swap ? left_stride : right_stride);
    if (out == hal::PixelFormat::rgb8) {
      yuyv_row_to_rgb(s, w, a);
      yuyv_row_to_rgb(s + 2 * w, w, b);
    } else {
      yuyv_row_to_grey(s, w, a);
      yuyv_row_to_grey(s + 2 * w, w, b);
    }
  }
}

void split_sbs_grey(const std::uint8_t* src, std::size_t src_stride, int w, int h, hal::PixelFormat out, bool swap,
                    std::uint8_t* left, std::size_t left_stride, std::uint8_t* right, std::size_t right_stride) {
  assert(src && left && right && w > 0 && h > 0);
  std::uint8_t* first = swap ? right : left;
  std::uint8_t* second = swap ? left : right;
  const std::size_t first_stride = swap ? right_stride : left_stride;
  const std::size_t second_stride = swap ? left_stride : right_stride;
  if (out == hal::PixelFormat::rgb8) {
    grey_to_rgb(src, src_stride, w, h, first, first_stride);
    grey_to_rgb(src + w, src_stride, w, h, second, second_stride);
    return;
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = src + static_cast<std::size_t>(y) * src_stride;
    std::memcpy(first + static_cast<std::size_t>(y) * first_stride, s, static_cast<std::size_t>(w));
    std::memcpy(second + static_cast<std::size_t>(y) * second_stride, s + w, static_cast<std::size_t>(w));
  }
}

}  // namespace hc::drivers::decode
