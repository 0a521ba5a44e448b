// drivers/pattern/pattern_camera.cpp — a synthetic stereo test pattern.
#include "pattern/pattern_camera.hpp"

namespace hc::drivers {

hal::Status PatternCamera::open() {
  if (info_.width < 16 || info_.height < 16) return hal::Status::invalid_argument;
  sequence_ = 0;
  next_due_us_ = clock_.now_us();
  return hal::Status::ok;
}

std::uint8_t PatternCamera::texture(int x, int y) {
  // Integer hash of the 4x4 cell: a random-dot texture that block matching can lock on to.
  std::uint32_t h = static_cast<std::uint32_t>(x / 4) * 73856093u ^ static_cast<std::uint32_t>(y / 4) * 19349663u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<std::uint8_t>(40 + (h & 0x7f));
}

hal::Status PatternCamera::grab(hal::StereoFrame& f, std::uint32_t timeout_ms) {
  const int w = info_.width, h = info_.height;
  const std::uint32_t bpp = hal::bytes_per_pixel(info_.format);
  const std::uint32_t need = static_cast<std::uint32_t>(w) * bpp;
  if (f.left.stride_bytes < need || f.right.stride_bytes < need ||
      f.left.capacity_bytes < f.left.stride_bytes * static_cast<std::uint32_t>(h) ||
      f.right.capacity_bytes < f.right.stride_bytes * static_cast<std::uint32_t>(h))
    return hal::Status::no_space;
  if (info_.fps > 0) {
    std::uint64_t now = clock_.now_us();
    if (next_due_us_ > now) {
      if (next_due_us_ - now > static_cast<std::uint64_t>(timeout_ms) * 1000u) {
        clock_.sleep_us(static_cast<std::uint64_t>(timeout_ms) * 1000u);
        return hal::Status::timeout;
      }
      clock_.sleep_us(next_due_us_ - now);
    }
    next_due_us_ += static_cast<std::uint64_t>(1e6 / info_.fps);
  }
  const int bw = w / 8, bh = h / 3;
  const int period = w + bw;
  const int bx = static_cast<int>(sequence_ * 4 % static_cast<std::uint32_t>(period)) - bw;
  const int by = h / 3;
  for (int y = 0; y < h; ++y) {
    std::uint8_t* L = f.left.data + static_cast<std::size_t>(y) * f.left.stride_bytes;
    std::uint8_t* R = f.right.data + static_cast<std::size_t>(y) * f.right.stride_bytes;
    const bool in_rows = y >= by && y < by + bh;
    for (int x = 0; x < w; ++x) {
      // Left pixel x sees the scene point that the right camera sees at x - d.
      const bool block_l = in_rows && x >= bx && x < bx + bw;
      const bool block_r = in_rows && x + block_disparity_px >= bx && x + block_disparity_px < bx + bw;
      std::uint8_t vl = block_l ? static_cast<std::uint8_t>(255 - texture(x - bx, y))
                                : texture(x, y);
      std::uint8_t vr = block_r ? static_cast<std::uint8_t>(255 - texture(x + block_disparity_px - bx, y))
                                : texture(x + backdrop_disparity_px, y);
      for (std::uint32_t c = 0; c < bpp; ++c) {
        L[static_cast<std::uint32_t>(x) * bpp + c] = vl;
        R[static_cast<std::uint32_t>(x) * bpp + c] = vr;
      }
    }
  }
  f.left.width = f.right.width = static_cast<std::uint16_t>(w);
  f.left.height = f.right.height = static_cast<std::uint16_t>(h);
  f.left.format = f.right.format = info_.format;
  f.timestamp_us = clock_.now_us();
  f.sequence = sequence_++;
  f.dropped = 0;
  return hal::Status::ok;
}

}  // namespace hc::drivers
