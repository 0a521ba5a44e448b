// firmware/image.hpp — non-owning image views and fixed-capacity image storage.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace hc::fw {

// A view of `width` x `height` pixels of `channels` T each, rows `stride` elements apart.
template <typename T>
struct ImageView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;    // elements (not bytes) between row starts
  int channels = 1;

  T* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  T& at(int x, int y, int c = 0) const { return row(y)[x * channels + c]; }
  bool valid() const { return data != nullptr && width > 0 && height > 0 && stride >= width * channels; }
  operator ImageView<const T>() const { return {data, width, height, stride, channels}; }
};

// Storage for up to MaxW x MaxH pixels of C channels, held inside the object (no heap).
// resize() beyond capacity returns false and leaves the image unchanged.
template <typename T, int MaxW, int MaxH, int C = 1>
class StaticImage {
 public:
  bool resize(int w, int h) {
    if (w <= 0 || h <= 0 || w > MaxW || h > MaxH) return false;
    width_ = w;
    height_ = h;
    return true;
  }
  ImageView<T> view() { return {buf_, width_, height_, width_ * C, C}; }
  ImageView<const T> view() const { return {buf_, width_, height_, width_ * C, C}; }
  int width() const { return width_; }
  int height() const { return height_; }
  static constexpr std::size_t capacity() { return static_cast<std::size_t>(MaxW) * MaxH * C; }

 private:
  T buf_[static_cast<std::size_t>(MaxW) * MaxH * C] = {};
  int width_ = 0;
  int height_ = 0;
};

// Are the four 16-bit values at p all zero? (One 64-bit load.)
inline bool zero_u16x4(const std::uint16_t* p) {
  std::uint64_t four;
  std::memcpy(&four, p, sizeof four);
  return four == 0;
}

// Are the sixteen 16-bit values at p all zero? (Four 64-bit loads.)
inline bool zero_u16x16(const std::uint16_t* p) {
  std::uint64_t v[4];
  std::memcpy(v, p, sizeof v);
  return (v[0] | v[1] | v[2] | v[3]) == 0;
}

// Narrows [lo, hi] to the first and last non-zero value of a 16-bit row (e.g. a disparity row,
// mostly empty), sixteen, then four values at a time from both ends. lo > hi afterwards when there is none.
inline void nonzero_extent(const std::uint16_t* row, int& lo, int& hi) {
  while (lo + 15 <= hi && zero_u16x16(row + lo)) lo += 16;
  while (lo + 3 <= hi && zero_u16x4(row + lo)) lo += 4;
  while (lo <= hi && row[lo] == 0) ++lo;
  while (hi - 15 >= lo && zero_u16x16(row + hi - 15)) hi -= 16;
  while (hi - 3 >= lo && zero_u16x4(row + hi - 3)) hi -= 4;
  while (hi >= lo && row[hi] == 0) --hi;
}

}  // namespace hc::fw
