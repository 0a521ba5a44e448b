// drivers/replay/replay_camera.cpp — plays a replay directory into caller buffers, paced or as fast as possible.
#include "replay/replay_camera.hpp"

#include <cstdio>
#include <cstring>

#include "imageio/image_io.hpp"

namespace hc::drivers {
namespace {

// Colour (0 R, 1 G, 2 B) of mosaic site (x, y) for a 2x2 pattern name.
int bayer_colour(const char* pattern, int x, int y) {
  const char c = pattern[(y & 1) * 2 + (x & 1)];
  return c == 'R' ? 0 : (c == 'G' ? 1 : 2);
}

// Neighbour index i (i in [-1, n]) mirrored about the border, which keeps the Bayer phase; in a
// frame one pixel wide or high there is nothing to mirror to: the pixel itself.
int neighbour(int i, int n) {
  if (i < 0) i = 1;
  if (i >= n) i = n - 2;
  return i < 0 ? 0 : i;
}

}  // namespace

void demosaic_bayer(const std::uint8_t* raw, int width, int height, const char* pattern, hal::PixelFormat format,
                    std::uint8_t* dst, std::size_t dst_stride) {
  for (int y = 0; y < height; ++y) {
    std::uint8_t* d = dst + dst_stride * static_cast<std::size_t>(y);
    for (int x = 0; x < width; ++x) {
      // Average of each colour over the 3x3 neighbourhood (clamped at the border): for the
      // pixel's own colour that is the sample itself, weighted 4x so a flat field stays flat.
      int sum[3] = {0, 0, 0}, cnt[3] = {0, 0, 0};
      const int own = bayer_colour(pattern, x, y);
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = neighbour(y + dy, height);
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = neighbour(x + dx, width);
          const int c = bayer_colour(pattern, xx, yy);
          if (c == own && (dx != 0 || dy != 0)) continue;
          sum[c] += raw[static_cast<std::size_t>(yy) * static_cast<std::size_t>(width) + static_cast<std::size_t>(xx)];
          ++cnt[c];
        }
      }
      std::uint8_t rgb[3];
      for (int c = 0; c < 3; ++c) rgb[c] = static_cast<std::uint8_t>(cnt[c] > 0 ? (sum[c] + cnt[c] / 2) / cnt[c] : 0);
      if (format == hal::PixelFormat::rgb8) {
        d[3 * x] = rgb[0];
        d[3 * x + 1] = rgb[1];
        d[3 * x + 2] = rgb[2];
      } else {
        d[x] = static_cast<std::uint8_t>((77 * rgb[0] + 150 * rgb[1] + 29 * rgb[2] + 128) >> 8);
      }
    }
  }
}

hal::Status ReplayCamera::open() {
  opened_ = false;
  error_.clear();
  if (!read_calib(dir_, calib_, error_)) {
    ++read_errors_;
    return hal::Status::bad_format;
  }
  frames_ = count_replay_frames(dir_, ext_);
  if (frames_ == 0) {
    error_ = dir_ + ": no frames (expected left/000000.png and right/000000.png)";
    ++read_errors_;
    return hal::Status::no_device;
  }
  if (!reader_) reader_ = std::make_unique<ImageReader>();
  path_cap_ = dir_.size() + 32;
  path_ = std::make_unique<char[]>(path_cap_);
  if (!calib_.bayer.empty())
    raw_ = std::make_unique<std::uint8_t[]>(static_cast<std::size_t>(calib_.info.width) * calib_.info.height);
  else
    raw_.reset();
  next_ = 0;
  sequence_ = 0;
  start_us_ = 0;
  opened_ = true;
  return hal::Status::ok;
}

hal::Status ReplayCamera::info(hal::CameraInfo& out) const {
  if (!opened_) return hal::Status::no_device;
  out = calib_.info;
  out.format = format_;
  return hal::Status::ok;
}

void ReplayCamera::close() {
  opened_ = false;
  path_.reset();
  raw_.reset();
  reader_.reset();
}

void ReplayCamera::demosaic_into(hal::ImageBuffer& buf) const {
  demosaic_bayer(raw_.get(), calib_.info.width, calib_.info.height, calib_.bayer.c_str(), format_, buf.data,
                 buf.stride_bytes);
}

hal::Status ReplayCamera::read_side(const char* side, hal::ImageBuffer& buf) {
  std::snprintf(path_.get(), path_cap_, "%s/%s/%06u%s", dir_.c_str(), side, static_cast<unsigned>(next_), ext_.c_str());
  const int w = calib_.info.width, h = calib_.info.height;
  bool ok;
  if (raw_) {
    ok = reader_->read_into(path_.get(), w, h, 1, raw_.get(), static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
                         static_cast<std::size_t>(w), error_);
    if (ok) demosaic_into(buf);
  } else {
    ok = reader_->read_into(path_.get(), w, h, static_cast<int>(hal::bytes_per_pixel(format_)), buf.data,
                         buf.capacity_bytes, buf.stride_bytes, error_);
  }
  if (!ok) {
    ++read_errors_;
    return hal::Status::bad_format;
  }
  buf.width = static_cast<std::uint16_t>(w);
  buf.height = static_cast<std::uint16_t>(h);
  buf.format = format_;
  return hal::Status::ok;
}

hal::Status ReplayCamera::grab(hal::StereoFrame& f, std::uint32_t timeout_ms) {
  if (!opened_) return hal::Status::no_device;
  const std::uint32_t w = calib_.info.width, h = calib_.info.height;
  const std::uint32_t row = w * hal::bytes_per_pixel(format_);
  for (hal::ImageBuffer* b : {&f.left, &f.right})
    if (b->data == nullptr || b->stride_bytes < row || b->capacity_bytes < b->stride_bytes * (h - 1u) + row)
      return hal::Status::no_space;
  if (next_ >= frames_) {
    if (!loop_) return hal::Status::end_of_stream;
    next_ = 0;
  }
  const double fps = calib_.info.fps;
  if (realtime_ && fps > 0) {
    const std::uint64_t now = clock_.now_us();
    if (sequence_ == 0) start_us_ = now;
    const std::uint64_t due = start_us_ + static_cast<std::uint64_t>(static_cast<double>(sequence_) * 1e6 / fps);
    if (due > now) {
      const std::uint64_t wait = due - now;
      if (wait > static_cast<std::uint64_t>(timeout_ms) * 1000u) {
        clock_.sleep_us(static_cast<std::uint64_t>(timeout_ms) * 1000u);
        return hal::Status::timeout;
      }
      clock_.sleep_us(wait);
    }
  }
  hal::Status s = read_side("left", f.left);
  if (s == hal::Status::ok) s = read_side("right", f.right);
  if (s != hal::Status::ok) return s;
  f.timestamp_us = fps > 0 ? static_cast<std::uint64_t>(static_cast<double>(sequence_) * 1e6 / fps) : clock_.now_us();
  f.sequence = sequence_++;
  f.dropped = 0;
  ++next_;
  return hal::Status::ok;
}

}  // namespace hc::drivers
