// tests/fuzz/fuzz_decode.cpp — arbitrary camera frames (Bumblebee2 interleaved, Bayer, YUYV/GREY side by side) and sizes through every frame decoder.
// Input: [decoder][width][height][padding][flags][frame bytes...]. Sizes are what the drivers
// check before decoding (v4l2: bytesperline x (h - 1) + the frame row; dc1394: the stride;
// replay: any calib.ini size >= 1 x 1), and every source and destination is a heap buffer of
// exactly that many bytes, so a decoder reading or writing one byte too far is caught. Cheap
// invariants: interleave(deinterleave(f)) == f, demosaic keeps each site's own sample (mosaic of
// the demosaiced image is the mosaic), grey paths copy the Y/grey samples exactly.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "decode/decode.hpp"
#include "replay/replay_camera.hpp"

namespace {

namespace dec = hc::drivers::decode;
using hc::hal::PixelFormat;

[[noreturn]] void fail(const char* what, int w, int h) {
  std::fprintf(stderr, "fuzz_decode: %s (%d x %d)\n", what, w, h);
  std::abort();
}

// A buffer of exactly n bytes filled from the fuzz bytes (repeated; zeros when there are none).
std::unique_ptr<std::uint8_t[]> frame(std::size_t n, const std::uint8_t* p, std::size_t len) {
  auto b = std::make_unique<std::uint8_t[]>(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = len ? p[i % len] : 0;
  return b;
}
std::unique_ptr<std::uint8_t[]> out(std::size_t n) { return std::make_unique<std::uint8_t[]>(n); }

// Bytes of an image of h rows of `row` bytes, `stride` apart.
std::size_t span(std::size_t stride, int h, std::size_t row) { return stride * static_cast<std::size_t>(h - 1) + row; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  const int op = data[0] % 7;
  int w = 1 + data[1];
  const int h = 1 + data[2] % 64;
  const std::size_t pad = data[3] % 16;
  const std::uint8_t flags = data[4];
  const std::uint8_t* px = data + 5;
  const std::size_t n = size - 5;
  const PixelFormat fmt = (flags & 1) ? PixelFormat::gray8 : PixelFormat::rgb8;
  const std::size_t bpp = hc::hal::bytes_per_pixel(fmt);
  const bool swap = (flags & 2) != 0;
  const std::size_t W = static_cast<std::size_t>(w);

  switch (op) {
    case 0: {  // dc1394 Bumblebee2: 16-bit interleaved, byte 0 right, byte 1 left
      const std::size_t stride = 2 * W + pad;
      auto src = frame(span(stride, h, 2 * W), px, n);
      const std::size_t pstride = W + (flags >> 4);
      auto l = out(span(pstride, h, W)), r = out(span(pstride, h, W));
      dec::deinterleave_bb2(src.get(), stride, w, h, l.get(), pstride, r.get(), pstride);
      auto back = out(span(stride, h, 2 * W));
      dec::interleave_bb2(l.get(), pstride, r.get(), pstride, w, h, back.get(), stride);
      for (int y = 0; y < h; ++y)
        if (std::memcmp(back.get() + y * stride, src.get() + y * stride, 2 * W) != 0)
          fail("interleave(deinterleave) differs", w, h);
      break;
    }
    case 1: {  // dc1394 / headcount decode: bilinear demosaic (width, height >= 2)
      if (w < 2 || h < 2) return 0;
      const dec::Bayer pattern = static_cast<dec::Bayer>((flags >> 2) % 5);
      const std::size_t sstride = W + pad, dstride = 3 * W + (flags >> 4);
      auto src = frame(span(sstride, h, W), px, n);
      auto rgb = out(span(dstride, h, 3 * W));
      dec::demosaic_bilinear(src.get(), sstride, w, h, pattern, rgb.get(), dstride);
      auto mos = out(span(W, h, W));
      dec::mosaic(rgb.get(), dstride, w, h, pattern, mos.get(), W);
      for (int y = 0; y < h; ++y)
        if (std::memcmp(mos.get() + y * W, src.get() + y * sstride, W) != 0) fail("demosaic lost a site's own sample", w, h);
      auto grey = out(span(W, h, W));
      dec::rgb_to_grey(rgb.get(), dstride, w, h, grey.get(), W);  // the dc1394 gray8 path
      break;
    }
    case 2: {  // v4l2 YUYV side by side: (2w) x h, 2 bytes per pixel, w even
      w &= ~1;
      if (w < 2) return 0;
      const std::size_t W2 = static_cast<std::size_t>(w);
      const std::size_t bpl = 4 * W2 + 2 * pad;  // bytesperline >= the row
      auto src = frame(span(bpl, h, 4 * W2), px, n);
      const std::size_t ostride = W2 * bpp + (flags >> 4);
      auto l = out(span(ostride, h, W2 * bpp)), r = out(span(ostride, h, W2 * bpp));
      dec::split_sbs_yuyv(src.get(), bpl, w, h, fmt, swap, l.get(), ostride, r.get(), ostride);
      if (fmt == PixelFormat::gray8) {
        const std::uint8_t* first = swap ? r.get() : l.get();
        const std::uint8_t* second = swap ? l.get() : r.get();
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            if (first[y * ostride + x] != src[y * bpl + 2 * x] || second[y * ostride + x] != src[y * bpl + 2 * (w + x)])
              fail("YUYV grey is not the Y samples", w, h);
      }
      break;
    }
    case 3: {  // v4l2 GREY side by side: (2w) x h, 1 byte per pixel
      const std::size_t bpl = 2 * W + pad;
      auto src = frame(span(bpl, h, 2 * W), px, n);
      const std::size_t ostride = W * bpp + (flags >> 4);
      auto l = out(span(ostride, h, W * bpp)), r = out(span(ostride, h, W * bpp));
      dec::split_sbs_grey(src.get(), bpl, w, h, fmt, swap, l.get(), ostride, r.get(), ostride);
      const std::uint8_t* first = swap ? r.get() : l.get();
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (first[y * ostride + x * bpp] != src[y * bpl + x]) fail("GREY split did not copy the samples", w, h);
      break;
    }
    case 4: {  // grey <-> RGB
      const std::size_t gstride = W + pad;
      auto g = frame(span(gstride, h, W), px, n);
      auto rgb = out(span(3 * W, h, 3 * W));
      dec::grey_to_rgb(g.get(), gstride, w, h, rgb.get(), 3 * W);
      auto g2 = out(span(W, h, W));
      dec::rgb_to_grey(rgb.get(), 3 * W, w, h, g2.get(), W);
      for (int y = 0; y < h; ++y)
        if (std::memcmp(g2.get() + y * W, g.get() + y * gstride, W) != 0) fail("rgb_to_grey(grey_to_rgb(g)) != g", w, h);
      break;
    }
    case 5: {  // one YUYV row
      w &= ~1;
      if (w < 2) return 0;
      auto src = frame(2 * static_cast<std::size_t>(w), px, n);
      auto rgb = out(3 * static_cast<std::size_t>(w));
      auto grey = out(static_cast<std::size_t>(w));
      dec::yuyv_row_to_rgb(src.get(), w, rgb.get());
      dec::yuyv_row_to_grey(src.get(), w, grey.get());
      break;
    }
    default: {  // the replay camera's raw frames: calib.ini `bayer = ...`, any size >= 1 x 1
      static const char* const kPatterns[4] = {"RGGB", "BGGR", "GRBG", "GBRG"};
      const char* pattern = kPatterns[(flags >> 2) % 4];
      auto raw = frame(W * static_cast<std::size_t>(h), px, n);
      const std::size_t dstride = W * bpp + (flags >> 4);
      auto dst = out(span(dstride, h, W * bpp));
      hc::drivers::demosaic_bayer(raw.get(), w, h, pattern, fmt, dst.get(), dstride);
      break;
    }
  }
  return 0;
}
