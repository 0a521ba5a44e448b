// drivers/imageio/image_io.hpp — reading and writing PNG (libpng) and PGM/PPM images, 8 or 16 bits per sample.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hc::drivers {

// An image in memory, rows packed (stride = width * channels samples). Configuration-time and
// tool use only: it allocates. The per-frame replay path reads into caller buffers instead.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;  // 1 grey, 3 RGB
  int bits = 8;      // 8: pixels8 holds the samples; 16: pixels16 does
  std::vector<std::uint8_t> pixels8;
  std::vector<std::uint16_t> pixels16;
};

// Reads .png (grey, grey+alpha, RGB, RGBA, palette; 8 or 16 bit; alpha dropped) or .pgm/.ppm
// (P5/P6, maxval <= 65535; 16-bit big-endian as the format says). Chosen by content, not name.
// false with err = "PATH: reason" on any failure; never crashes on a malformed file.
bool read_image(const std::string& path, Image& out, std::string& err);

// Reads an 8-bit image directly into a caller buffer of capacity_bytes with rows of
// stride_bytes, converting to `want_channels` (1 or 3). For the replay driver: no allocation
// beyond libpng's own row decoding state. false with err on failure or size mismatch.
bool read_image_into(const std::string& path, int want_width, int want_height, int want_channels,
                     std::uint8_t* dst, std::size_t capacity_bytes, std::size_t stride_bytes, std::string& err);
// The same with a C string path, so that a caller with a fixed path buffer allocates nothing.
bool read_image_into(const char* path, int want_width, int want_height, int want_channels, std::uint8_t* dst,
                     std::size_t capacity_bytes, std::size_t stride_bytes, std::string& err);

// Reads 8-bit PNG/PGM/PPM into caller buffers like read_image_into, but with no heap use per
// image: libpng and zlib draw on an arena allocated once in the constructor, and the file is read
// with POSIX read() through a fixed buffer. For per-frame readers (the replay camera). An image
// that needs more than arena_bytes of decoder state fails (counted in arena_overflows()).
// Error messages are built only on failure. Thread safety: one thread per reader.
class ImageReader {
 public:
  explicit ImageReader(std::size_t arena_bytes = 512 * 1024);
  bool read_into(const char* path, int want_width, int want_height, int want_channels, std::uint8_t* dst,
                 std::size_t capacity_bytes, std::size_t stride_bytes, std::string& err);
  std::uint32_t arena_overflows() const { return arena_overflows_; }
  std::size_t arena_peak_bytes() const { return arena_used_; }  // decoder memory of the last image

 private:
  friend struct ImageReaderAccess;
  static constexpr std::size_t kBufBytes = 64 * 1024;
  bool read_open_file(int want_width, int want_height, int want_channels, std::uint8_t* dst, std::size_t stride_bytes,
                      const char* path, std::string& err);
  std::unique_ptr<std::uint8_t[]> arena_;
  std::size_t arena_bytes_ = 0;
  std::size_t arena_used_ = 0;
  std::uint32_t arena_overflows_ = 0;
  std::unique_ptr<std::uint8_t[]> buf_;
  std::size_t buf_pos_ = 0, buf_len_ = 0;
  int fd_ = -1;
};

// Writes by extension: .png (libpng, 8 or 16 bit), .pgm (P5, 1 channel), .ppm (P6, 3 channels).
bool write_image(const std::string& path, const Image& img, std::string& err);
bool write_image8(const std::string& path, int width, int height, int channels, const std::uint8_t* data,
                  std::size_t stride_bytes, std::string& err);
// 16-bit single-channel PGM (P5, maxval 65535, big-endian), e.g. disparity x 16.
bool write_pgm16(const std::string& path, int width, int height, const std::uint16_t* data, std::size_t stride_elems,
                 std::string& err);

}  // namespace hc::drivers
