// tests/fuzz/fuzz_image_io.cpp — arbitrary bytes as an image file (PNG via libpng, PGM/PPM, lying headers) through every reader of image_io.
// Input: byte 0 options (bit 0: read into 3 channels, else 1; bits 1-3: row padding), bytes 1-2:
// the size asked of the caller-buffer readers when read_image() fails; the rest is the file
// (written to a temp file: the readers take paths). Invariants: read_image() either fails with
// "PATH: why" or returns a consistent image (sizes in range, the pixel vector exactly
// width x height x channels); read_image_into() and ImageReader::read_into() never write outside
// a buffer of exactly stride x (height - 1) + row bytes, agree with each other, refuse a size the
// file does not have, and return the pixels read_image() returned.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "imageio/image_io.hpp"

namespace {

using hc::drivers::Image;

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_image_io: %s %s\n", what, detail.c_str());
  std::abort();
}

const std::string& temp_path() {
  static const std::string p = "/tmp/fuzz_image_io." + std::to_string(::getpid()) + ".img";
  return p;
}

hc::drivers::ImageReader& reader() {
  static hc::drivers::ImageReader* r = new hc::drivers::ImageReader();  // the replay camera's arena size
  return *r;
}

void check_error(const std::string& err, const std::string& path) {
  if (err.size() <= path.size() + 2 || err.compare(0, path.size() + 2, path + ": ") != 0)
    fail("error message is not 'PATH: why':", err);
}

// Both caller-buffer readers on (w, h, channels); returns whether they succeeded, and the pixels.
bool read_into_both(const std::string& path, int w, int h, int ch, std::size_t pad, std::vector<std::uint8_t>& px) {
  const std::size_t row = static_cast<std::size_t>(w) * static_cast<std::size_t>(ch);
  const std::size_t stride = row + pad;
  const std::size_t cap = stride * static_cast<std::size_t>(h - 1) + row;
  auto a = std::make_unique<std::uint8_t[]>(cap);
  auto b = std::make_unique<std::uint8_t[]>(cap);
  std::string ea, eb;
  const bool ok_a = hc::drivers::read_image_into(path, w, h, ch, a.get(), cap, stride, ea);
  const std::uint32_t overflows = reader().arena_overflows();
  const bool ok_b = reader().read_into(path.c_str(), w, h, ch, b.get(), cap, stride, eb);
  if (!ok_a) check_error(ea, path);
  if (!ok_b) check_error(eb, path);
  if (ok_b && !ok_a) fail("ImageReader read what read_image_into refused:", ea);
  if (ok_a && !ok_b && reader().arena_overflows() == overflows) fail("read_image_into read what ImageReader refused:", eb);
  if (!ok_a) return false;
  px.resize(static_cast<std::size_t>(h) * row);
  for (int y = 0; y < h; ++y)
    std::memcpy(px.data() + static_cast<std::size_t>(y) * row, a.get() + static_cast<std::size_t>(y) * stride, row);
  if (ok_b) {
    for (int y = 0; y < h; ++y)
      if (std::memcmp(a.get() + static_cast<std::size_t>(y) * stride, b.get() + static_cast<std::size_t>(y) * stride, row) != 0)
        fail("read_image_into and ImageReader decoded different pixels");
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const int want_ch = (data[0] & 1) ? 3 : 1;
  const std::size_t pad = (data[0] >> 1) & 7;
  const std::string& path = temp_path();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) fail("cannot write", path);
    if (size > 3) std::fwrite(data + 3, 1, size - 3, f);
    std::fclose(f);
  }
  Image img;
  std::string err;
  const bool ok = hc::drivers::read_image(path, img, err);
  int w = 1 + data[1] % 64, h = 1 + data[2] % 64;
  if (!ok) {
    check_error(err, path);
  } else {
    if (img.width < 1 || img.height < 1 || (img.channels != 1 && img.channels != 3) || (img.bits != 8 && img.bits != 16))
      fail("read_image returned an impossible image");
    const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) *
                          static_cast<std::size_t>(img.channels);
    if (img.bits == 8 ? (img.pixels8.size() != n || !img.pixels16.empty()) : (img.pixels16.size() != n || !img.pixels8.empty()))
      fail("pixel vector does not match width x height x channels");
    w = img.width;
    h = img.height;
  }
  if (static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3u > (1u << 22)) return 0;

  std::vector<std::uint8_t> px;
  const bool ok_into = read_into_both(path, w, h, want_ch, pad, px);
  const bool is_png = size >= 11 && std::memcmp(data + 3, "\x89PNG\r\n\x1a\n", 8) == 0;
  if (ok && !is_png && img.bits == 8 && static_cast<std::size_t>(w) * static_cast<std::size_t>(img.channels) <= 4096u * 3u &&
      !ok_into)
    fail("read_image read a PGM/PPM the caller-buffer readers refused");
  if (ok_into && !ok) fail("the caller-buffer readers read a file read_image refused:", err);
  if (ok && ok_into && img.channels == want_ch) {
    for (std::size_t i = 0; i < px.size(); ++i) {
      const std::uint8_t v = img.bits == 8 ? img.pixels8[i] : static_cast<std::uint8_t>(img.pixels16[i] >> 8);
      if (px[i] != v) fail("the caller-buffer readers and read_image decoded different pixels");
    }
  }
  // A size the file does not have is refused.
  std::vector<std::uint8_t> wrong;
  if (ok && read_into_both(path, w + 1, h, want_ch, pad, wrong)) fail("a wrong width was accepted");
  return 0;
}
