// drivers/imageio/image_io.cpp — PNG (libpng, setjmp error handling) and PGM/PPM reading and writing.
#include "imageio/image_io.hpp"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>

#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

namespace hc::drivers {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

bool fail(std::string& err, const std::string& path, const char* why) {
  err = path + ": " + why;
  return false;
}
bool fail(std::string& err, const char* path, const char* why) { return fail(err, std::string(path), why); }

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    char c = s[s.size() - n + i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != suffix[i]) return false;
  }
  return true;
}

// ---- PNM ------------------------------------------------------------------------------------

// Reads one header integer, skipping whitespace and '#' comments. -1 on failure.
template <typename Getc>
long pnm_int(Getc&& getc) {
  int c = getc();
  for (;;) {
    while (c == ' ' || c == '\t' || c == '\n' || c == '\r') c = getc();
    if (c == '#') {
      while (c != '\n' && c != EOF) c = getc();
      continue;
    }
    break;
  }
  if (c < '0' || c > '9') return -1;
  long v = 0;
  while (c >= '0' && c <= '9') {
    v = v * 10 + (c - '0');
    if (v > 1000000) return -1;
    c = getc();
  }
  // exactly one whitespace byte ends the header value (c consumed it)
  if (c != ' ' && c != '\t' && c != '\n' && c != '\r') return -1;
  return v;
}

struct PnmHeader {
  int width = 0;
  int height = 0;
  int channels = 0;
  int maxval = 0;
};

template <typename Getc>
bool pnm_header_from(Getc&& getc, PnmHeader& h, const char* path, std::string& err) {
  const int m0 = getc();
  const int m1 = getc();
  if (m0 != 'P' || (m1 != '5' && m1 != '6')) return fail(err, path, "not a binary PGM/PPM (P5/P6)");
  h.channels = m1 == '5' ? 1 : 3;
  const long w = pnm_int(getc);
  const long hh = pnm_int(getc);
  const long mv = pnm_int(getc);
  if (w <= 0 || hh <= 0 || w > 65535 || hh > 65535) return fail(err, path, "bad PGM/PPM size");
  if (mv <= 0 || mv > 65535) return fail(err, path, "bad PGM/PPM maxval");
  h.width = static_cast<int>(w);
  h.height = static_cast<int>(hh);
  h.maxval = static_cast<int>(mv);
  return true;
}

// Bytes from the read position to the end of a regular file; SIZE_MAX when that is unknown.
std::size_t bytes_left(std::FILE* f) {
  struct stat st {};
  const long at = std::ftell(f);
  if (at < 0 || ::fstat(::fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) return SIZE_MAX;
  return st.st_size > at ? static_cast<std::size_t>(st.st_size - at) : 0;
}

bool pnm_header(std::FILE* f, PnmHeader& h, const char* path, std::string& err) {
  return pnm_header_from([f]() { return std::fgetc(f); }, h, path, err);
}

bool read_pnm(std::FILE* f, const std::string& path, Image& out, std::string& err) {
  PnmHeader h;
  if (!pnm_header(f, h, path.c_str(), err)) return false;
  out.width = h.width;
  out.height = h.height;
  out.channels = h.channels;
  const std::size_t n = static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.height) *
                        static_cast<std::size_t>(h.channels);
  // A header can claim any size: the data must be in the file before it is allocated for.
  if (n * (h.maxval < 256 ? 1u : 2u) > bytes_left(f)) return fail(err, path, "truncated PGM/PPM data");
  if (h.maxval < 256) {
    out.bits = 8;
    out.pixels16.clear();
    out.pixels8.resize(n);
    if (std::fread(out.pixels8.data(), 1, n, f) != n) return fail(err, path, "truncated PGM/PPM data");
  } else {
    out.bits = 16;
    out.pixels8.clear();
    out.pixels16.resize(n);
    std::vector<std::uint8_t> raw(n * 2);
    if (std::fread(raw.data(), 1, raw.size(), f) != raw.size()) return fail(err, path, "truncated PGM/PPM data");
    for (std::size_t i = 0; i < n; ++i)
      out.pixels16[i] = static_cast<std::uint16_t>((raw[2 * i] << 8) | raw[2 * i + 1]);
  }
  return true;
}

// ---- PNG ------------------------------------------------------------------------------------

void png_error_fn(png_structp png, png_const_charp msg) {
  auto* err = static_cast<std::string*>(png_get_error_ptr(png));
  if (err != nullptr) *err = msg;
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

// Decodes a PNG to 8 or 16 bit grey or RGB (alpha stripped, palette expanded). `row_sink`
// receives each row; when force8 is set, 16-bit samples are reduced to 8 bits.
// The libpng state lives in this function; `msg` holds libpng's error text.
// Where decode_png gets its memory and bytes: nullptr = malloc and the FILE*.
struct PngSource {
  ImageReader* reader;
  png_malloc_ptr malloc_fn;
  png_free_ptr free_fn;
  png_rw_ptr read_fn;
};

// file_bytes (0 = unknown): the file's size, which bounds the image a header may claim.
template <typename Sink>
bool decode_png(std::FILE* f, const PngSource* src, bool force8, int want_channels, std::string& msg, int& width,
                int& height, int& channels, int& bits, Sink&& header_sink, void* row_ctx,
                std::uint8_t* (*row_ptr)(void*, int), std::size_t file_bytes = 0) {
  png_structp png = src == nullptr
                        ? png_create_read_struct(PNG_LIBPNG_VER_STRING, &msg, png_error_fn, png_warning_fn)
                        : png_create_read_struct_2(PNG_LIBPNG_VER_STRING, &msg, png_error_fn, png_warning_fn,
                                                   src->reader, src->malloc_fn, src->free_fn);
  if (png == nullptr) {
    msg = "libpng init failed";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    msg = "libpng init failed";
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  if (src == nullptr)
    png_init_io(png, f);
  else
    png_set_read_fn(png, src->reader, src->read_fn);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info);
  const png_uint_32 h = png_get_image_height(png, info);
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  // A header can claim any size: before the caller allocates for the rows, the compressed data
  // must be able to hold them (deflate expands at most 1032:1; each row has a filter byte).
  if (file_bytes != 0 && static_cast<std::size_t>(h) * (png_get_rowbytes(png, info) + 1u) / 1032u > file_bytes) {
    png_destroy_read_struct(&png, &info, nullptr);
    msg = "PNG data too short for its image size";
    return false;
  }
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if ((color & PNG_COLOR_MASK_ALPHA) != 0 || png_get_valid(png, info, PNG_INFO_tRNS)) png_set_strip_alpha(png);
  const bool is16 = depth == 16 && !force8;
  if (depth == 16) {
    if (force8)
      png_set_strip_16(png);
    else
      png_set_swap(png);  // host little-endian uint16 rows
  }
  const bool src_grey = (color & PNG_COLOR_MASK_COLOR) == 0;
  int out_channels = src_grey ? 1 : 3;
  if (want_channels == 3 && src_grey) {
    png_set_gray_to_rgb(png);
    out_channels = 3;
  } else if (want_channels == 1 && !src_grey) {
    png_set_rgb_to_gray_fixed(png, 1, 21268, 71514);  // Rec.709 weights x 1e5
    out_channels = 1;
  }
  png_read_update_info(png, info);
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  channels = out_channels;
  bits = is16 ? 16 : 8;
  const std::size_t rowbytes = png_get_rowbytes(png, info);
  if (rowbytes != static_cast<std::size_t>(w) * static_cast<std::size_t>(out_channels) * (is16 ? 2u : 1u)) {
    png_destroy_read_struct(&png, &info, nullptr);
    msg = "unexpected PNG row layout";
    return false;
  }
  if (!header_sink()) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  const int passes = png_set_interlace_handling(png);
  for (int pass = 0; pass < passes; ++pass)
    for (png_uint_32 y = 0; y < h; ++y) png_read_row(png, row_ptr(row_ctx, static_cast<int>(y)), nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

bool is_png(std::FILE* f) {
  unsigned char sig[8];
  const std::size_t n = std::fread(sig, 1, 8, f);
  std::rewind(f);
  return n == 8 && png_sig_cmp(sig, 0, 8) == 0;
}

struct ImageRows {
  Image* img;
};
std::uint8_t* image_row(void* ctx, int y) {
  Image& im = *static_cast<ImageRows*>(ctx)->img;
  const std::size_t row = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.channels);
  if (im.bits == 16) return reinterpret_cast<std::uint8_t*>(im.pixels16.data() + row * static_cast<std::size_t>(y));
  return im.pixels8.data() + row * static_cast<std::size_t>(y);
}

struct BufferRows {
  std::uint8_t* dst;
  std::size_t stride;
};
std::uint8_t* buffer_row(void* ctx, int y) {
  auto* b = static_cast<BufferRows*>(ctx);
  return b->dst + b->stride * static_cast<std::size_t>(y);
}

bool write_png(const std::string& path, int width, int height, int channels, int bits, const void* data,
               std::size_t stride_bytes, std::string& err) {
  FilePtr f(std::fopen(path.c_str(), "wb"));
  if (!f) return fail(err, path, "cannot create file");
  std::string msg;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &msg, png_error_fn, png_warning_fn);
  if (png == nullptr) return fail(err, path, "libpng init failed");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return fail(err, path, "libpng init failed");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return fail(err, path, msg.empty() ? "PNG write failed" : msg.c_str());
  }
  png_init_io(png, f.get());
  // Fast settings: replay directories are large and written in real time by `record`.
  png_set_compression_level(png, 1);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bits,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bits == 16) png_set_swap(png);
  const auto* base = static_cast<const std::uint8_t*>(data);
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(base + stride_bytes * static_cast<std::size_t>(y)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(f.get()) != 0) return fail(err, path, "write failed");
  return true;
}

bool check_dims(int width, int height, int channels, const std::string& path, std::string& err) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) return fail(err, path, "bad image size");
  if (channels != 1 && channels != 3) return fail(err, path, "channels must be 1 or 3");
  return true;
}

// One row of 8-bit samples from src_channels to dst_channels (1 or 3): copy, grey -> RGB by
// replication, or RGB -> grey with BT.709 luma weights.
void convert_row8(const std::uint8_t* src, int src_channels, std::uint8_t* dst, int dst_channels, int width) {
  if (src_channels == dst_channels) {
    std::memcpy(dst, src, static_cast<std::size_t>(width) * static_cast<std::size_t>(src_channels));
  } else if (src_channels == 1) {
    for (int x = 0; x < width; ++x) dst[3 * x] = dst[3 * x + 1] = dst[3 * x + 2] = src[x];
  } else {
    for (int x = 0; x < width; ++x)
      dst[x] = static_cast<std::uint8_t>((2126u * src[3 * x] + 7152u * src[3 * x + 1] + 722u * src[3 * x + 2] + 5000u) /
                                         10000u);
  }
}

}  // namespace

bool read_image(const std::string& path, Image& out, std::string& err) {
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) return fail(err, path, "cannot open");
  if (!is_png(f.get())) return read_pnm(f.get(), path, out, err);
  std::string msg;
  ImageRows rows{&out};
  auto header = [&]() {
    const std::size_t n = static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) *
                          static_cast<std::size_t>(out.channels);
    if (out.bits == 16) {
      out.pixels8.clear();
      out.pixels16.assign(n, 0);
    } else {
      out.pixels16.clear();
      out.pixels8.assign(n, 0);
    }
    return true;
  };
  const std::size_t size = bytes_left(f.get());
  if (!decode_png(f.get(), nullptr, false, 0, msg, out.width, out.height, out.channels, out.bits, header, &rows,
                  image_row, size == SIZE_MAX ? 0 : size))
    return fail(err, path, msg.empty() ? "PNG decode failed" : msg.c_str());
  return true;
}

bool read_image_into(const std::string& path, int want_width, int want_height, int want_channels, std::uint8_t* dst,
                     std::size_t capacity_bytes, std::size_t stride_bytes, std::string& err) {
  return read_image_into(path.c_str(), want_width, want_height, want_channels, dst, capacity_bytes, stride_bytes, err);
}

// Error paths build strings (they allocate); the success path allocates only inside libpng.
bool read_image_into(const char* path, int want_width, int want_height, int want_channels, std::uint8_t* dst,
                     std::size_t capacity_bytes, std::size_t stride_bytes, std::string& err) {
  if (want_channels != 1 && want_channels != 3) return fail(err, path, "want_channels must be 1 or 3");
  if (dst == nullptr || want_width <= 0 || want_height <= 0) return fail(err, path, "bad destination");
  const std::size_t row = static_cast<std::size_t>(want_width) * static_cast<std::size_t>(want_channels);
  if (stride_bytes < row || stride_bytes * static_cast<std::size_t>(want_height - 1) + row > capacity_bytes)
    return fail(err, path, "destination buffer too small");
  FilePtr f(std::fopen(path, "rb"));
  if (!f) return fail(err, path, "cannot open");
  if (is_png(f.get())) {
    std::string msg;  // empty: no allocation unless libpng reports an error
    int w = 0, h = 0, c = 0, bits = 0;
    auto header = [&]() {
      if (w != want_width || h != want_height) {
        msg = "image size " + std::to_string(w) + "x" + std::to_string(h) + " differs from the expected " +
              std::to_string(want_width) + "x" + std::to_string(want_height);
        return false;
      }
      return true;
    };
    BufferRows rows{dst, stride_bytes};
    if (!decode_png(f.get(), nullptr, true, want_channels, msg, w, h, c, bits, header, &rows, buffer_row))
      return fail(err, path, msg.empty() ? "PNG decode failed" : msg.c_str());
    return true;
  }
  PnmHeader hd;
  if (!pnm_header(f.get(), hd, path, err)) return false;
  if (hd.width != want_width || hd.height != want_height) return fail(err, path, "image size differs from the expected");
  if (hd.maxval > 255) return fail(err, path, "16-bit PGM/PPM cannot be read into an 8-bit buffer");
  // Row-at-a-time through a small stack buffer: no heap use.
  const std::size_t src_row = static_cast<std::size_t>(hd.width) * static_cast<std::size_t>(hd.channels);
  std::uint8_t tmp[4096 * 3];  // rows wider than 4096 RGB pixels are refused below
  if (src_row > sizeof(tmp)) return fail(err, path, "row too wide");
  for (int y = 0; y < hd.height; ++y) {
    if (std::fread(tmp, 1, src_row, f.get()) != src_row) return fail(err, path, "truncated PGM/PPM data");
    convert_row8(tmp, hd.channels, dst + stride_bytes * static_cast<std::size_t>(y), want_channels, hd.width);
  }
  return true;
}

bool write_image(const std::string& path, const Image& img, std::string& err) {
  if (!check_dims(img.width, img.height, img.channels, path, err)) return false;
  const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) *
                        static_cast<std::size_t>(img.channels);
  if (img.bits == 16) {
    if (img.pixels16.size() < n) return fail(err, path, "pixel data shorter than the image");
    if (ends_with(path, ".png"))
      return write_png(path, img.width, img.height, img.channels, 16, img.pixels16.data(),
                       static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.channels) * 2, err);
    if (ends_with(path, ".pgm") && img.channels == 1)
      return write_pgm16(path, img.width, img.height, img.pixels16.data(), static_cast<std::size_t>(img.width), err);
    if (ends_with(path, ".ppm") && img.channels == 3) {
      FilePtr f(std::fopen(path.c_str(), "wb"));
      if (!f) return fail(err, path, "cannot create file");
      std::fprintf(f.get(), "P6\n%d %d\n65535\n", img.width, img.height);
      std::vector<std::uint8_t> raw(n * 2);
      for (std::size_t i = 0; i < n; ++i) {
        raw[2 * i] = static_cast<std::uint8_t>(img.pixels16[i] >> 8);
        raw[2 * i + 1] = static_cast<std::uint8_t>(img.pixels16[i] & 0xFF);
      }
      if (std::fwrite(raw.data(), 1, raw.size(), f.get()) != raw.size()) return fail(err, path, "write failed");
      return true;
    }
    return fail(err, path, "unsupported extension/channel combination (use .png, .pgm for grey, .ppm for RGB)");
  }
  if (img.pixels8.size() < n) return fail(err, path, "pixel data shorter than the image");
  return write_image8(path, img.width, img.height, img.channels, img.pixels8.data(),
                      static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.channels), err);
}

bool write_image8(const std::string& path, int width, int height, int channels, const std::uint8_t* data,
                  std::size_t stride_bytes, std::string& err) {
  if (!check_dims(width, height, channels, path, err)) return false;
  if (data == nullptr) return fail(err, path, "no pixel data");
  const std::size_t row = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  if (stride_bytes < row) return fail(err, path, "stride shorter than a row");
  if (ends_with(path, ".png")) return write_png(path, width, height, channels, 8, data, stride_bytes, err);
  const bool pgm = ends_with(path, ".pgm");
  const bool ppm = ends_with(path, ".ppm");
  if (!(pgm && channels == 1) && !(ppm && channels == 3))
    return fail(err, path, "unsupported extension/channel combination (use .png, .pgm for grey, .ppm for RGB)");
  FilePtr f(std::fopen(path.c_str(), "wb"));
  if (!f) return fail(err, path, "cannot create file");
  std::fprintf(f.get(), "%s\n%d %d\n255\n", pgm ? "P5" : "P6", width, height);
  for (int y = 0; y < height; ++y)
    if (std::fwrite(data + stride_bytes * static_cast<std::size_t>(y), 1, row, f.get()) != row)
      return fail(err, path, "write failed");
  if (std::fflush(f.get()) != 0) return fail(err, path, "write failed");
  return true;
}

bool write_pgm16(const std::string& path, int width, int height, const std::uint16_t* data, std::size_t stride_elems,
                 std::string& err) {
  if (!check_dims(width, height, 1, path, err)) return false;
  if (data == nullptr || stride_elems < static_cast<std::size_t>(width)) return fail(err, path, "bad pixel data");
  FilePtr f(std::fopen(path.c_str(), "wb"));
  if (!f) return fail(err, path, "cannot create file");
  std::fprintf(f.get(), "P5\n%d %d\n65535\n", width, height);
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(width) * 2);
  for (int y = 0; y < height; ++y) {
    const std::uint16_t* r = data + stride_elems * static_cast<std::size_t>(y);
    for (int x = 0; x < width; ++x) {
      raw[2 * static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(r[x] >> 8);
      raw[2 * static_cast<std::size_t>(x) + 1] = static_cast<std::uint8_t>(r[x] & 0xFF);
    }
    if (std::fwrite(raw.data(), 1, raw.size(), f.get()) != raw.size()) return fail(err, path, "write failed");
  }
  if (std::fflush(f.get()) != 0) return fail(err, path, "write failed");
  return true;
}

// ---- ImageReader: no heap use per image ------------------------------------------------------

struct ImageReaderAccess {
  static png_voidp png_malloc_cb(png_structp png, png_alloc_size_t n) {
    auto* r = static_cast<ImageReader*>(png_get_mem_ptr(png));
    const std::size_t need = (static_cast<std::size_t>(n) + 15u) & ~static_cast<std::size_t>(15u);
    if (need > r->arena_bytes_ - r->arena_used_) {  // exhausted: libpng reports out of memory
      ++r->arena_overflows_;
      return nullptr;
    }
    void* p = r->arena_.get() + r->arena_used_;
    r->arena_used_ += need;
    return p;
  }
  static void png_free_cb(png_structp, png_voidp) {}  // the arena is reset per image
  static int getc(ImageReader& r) {
    if (r.buf_pos_ == r.buf_len_ && !refill(r)) return EOF;
    return r.buf_[r.buf_pos_++];
  }
  static bool refill(ImageReader& r) {
    r.buf_pos_ = 0;
    const ssize_t n = ::read(r.fd_, r.buf_.get(), ImageReader::kBufBytes);
    r.buf_len_ = n > 0 ? static_cast<std::size_t>(n) : 0;
    return r.buf_len_ > 0;
  }
  static std::size_t read(ImageReader& r, std::uint8_t* dst, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
      if (r.buf_pos_ == r.buf_len_ && !refill(r)) break;
      const std::size_t k = std::min(n - done, r.buf_len_ - r.buf_pos_);
      std::memcpy(dst + done, r.buf_.get() + r.buf_pos_, k);
      r.buf_pos_ += k;
      done += k;
    }
    return done;
  }
  static void png_read_cb(png_structp png, png_bytep data, png_size_t n) {
    auto* r = static_cast<ImageReader*>(png_get_io_ptr(png));
    if (read(*r, data, n) != n) png_error(png, "truncated PNG data");
  }
};

ImageReader::ImageReader(std::size_t arena_bytes)
    : arena_(std::make_unique<std::uint8_t[]>(arena_bytes)),
      arena_bytes_(arena_bytes),
      buf_(std::make_unique<std::uint8_t[]>(kBufBytes)) {}

bool ImageReader::read_into(const char* path, int want_width, int want_height, int want_channels, std::uint8_t* dst,
                            std::size_t capacity_bytes, std::size_t stride_bytes, std::string& err) {
  if (want_channels != 1 && want_channels != 3) return fail(err, path, "want_channels must be 1 or 3");
  if (dst == nullptr || want_width <= 0 || want_height <= 0) return fail(err, path, "bad destination");
  const std::size_t row = static_cast<std::size_t>(want_width) * static_cast<std::size_t>(want_channels);
  if (stride_bytes < row || stride_bytes * static_cast<std::size_t>(want_height - 1) + row > capacity_bytes)
    return fail(err, path, "destination buffer too small");
  fd_ = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) return fail(err, path, "cannot open");
  arena_used_ = 0;
  buf_pos_ = buf_len_ = 0;
  const bool ok = read_open_file(want_width, want_height, want_channels, dst, stride_bytes, path, err);
  ::close(fd_);
  fd_ = -1;
  return ok;
}

bool ImageReader::read_open_file(int want_width, int want_height, int want_channels, std::uint8_t* dst,
                                 std::size_t stride_bytes, const char* path, std::string& err) {
  std::uint8_t sig[8];
  const std::size_t n = ImageReaderAccess::read(*this, sig, 8);
  if (n == 8 && png_sig_cmp(sig, 0, 8) == 0) {
    if (buf_len_ < 8) return fail(err, path, "short read");
    buf_pos_ = 0;  // the whole signature is still in the buffer (the buffer holds >= 8 bytes)
    std::string msg;
    int w = 0, h = 0, c = 0, bits = 0;
    auto header = [&]() {
      if (w != want_width || h != want_height) {
        msg = "image size differs from the expected";
        return false;
      }
      return true;
    };
    BufferRows rows{dst, stride_bytes};
    const PngSource src{this, ImageReaderAccess::png_malloc_cb, ImageReaderAccess::png_free_cb,
                        ImageReaderAccess::png_read_cb};
    if (!decode_png(nullptr, &src, true, want_channels, msg, w, h, c, bits, header, &rows, buffer_row))
      return fail(err, path, msg.empty() ? "PNG decode failed" : msg.c_str());
    return true;
  }
  buf_pos_ = 0;
  if (buf_len_ < n) return fail(err, path, "short file");
  PnmHeader hd;
  if (!pnm_header_from([this]() { return ImageReaderAccess::getc(*this); }, hd, path, err)) return false;
  if (hd.width != want_width || hd.height != want_height) return fail(err, path, "image size differs from the expected");
  if (hd.maxval > 255) return fail(err, path, "16-bit PGM/PPM cannot be read into an 8-bit buffer");
  const std::size_t src_row = static_cast<std::size_t>(hd.width) * static_cast<std::size_t>(hd.channels);
  std::uint8_t tmp[4096 * 3];  // rows wider than 4096 RGB pixels are refused below
  if (src_row > sizeof(tmp)) return fail(err, path, "row too wide");
  for (int y = 0; y < hd.height; ++y) {
    if (ImageReaderAccess::read(*this, tmp, src_row) != src_row) return fail(err, path, "truncated PGM/PPM data");
    convert_row8(tmp, hd.channels, dst + stride_bytes * static_cast<std::size_t>(y), want_channels, hd.width);
  }
  return true;
}

}  // namespace hc::drivers
