// hal/camera.hpp — a rectified stereo camera source that grabs into caller-owned fixed buffers.
#pragma once
#include <cstdint>
#include "hal/status.hpp"

namespace hc::hal {

enum class PixelFormat : std::uint8_t { gray8 = 1, rgb8 = 3 };

constexpr std::uint32_t bytes_per_pixel(PixelFormat f) { return static_cast<std::uint32_t>(f); }

// One image in memory the caller owns. The driver writes width*height pixels of `format`
// with `stride_bytes` between rows and never writes past `capacity_bytes`.
struct ImageBuffer {
  std::uint8_t* data = nullptr;
  std::uint32_t capacity_bytes = 0;
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::uint32_t stride_bytes = 0;
  PixelFormat format = PixelFormat::rgb8;
};

struct StereoFrame {
  ImageBuffer left;
  ImageBuffer right;
  std::uint64_t timestamp_us = 0;  // capture time on the monotonic clock (or the stream's own)
  std::uint32_t sequence = 0;      // frame counter from the source, increments by one per frame
  std::uint32_t dropped = 0;       // frames the source lost since the previous grab
};

// Geometry of the rectified pair, as the 3D measurement needs it (Eqs. (2)-(3) of the paper).
// Floating point: this is configuration-time data.
struct CameraInfo {
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  PixelFormat format = PixelFormat::rgb8;
  double focal_px = 0;     // f/p: focal length in pixels
  double cx_px = 0;        // u0
  double cy_px = 0;        // v0
  double baseline_mm = 0;  // b
  double fps = 0;          // nominal frame rate; 0 = as fast as the source delivers
};

// Thread safety: one thread calls all methods. Timing: grab() returns within timeout_ms
// (+ one frame period for drivers that cannot be interrupted). Lifecycle: open() -> grab()* -> close();
// open() may allocate (ring buffers); grab() must not.
class StereoCamera {
 public:
  virtual ~StereoCamera() = default;
  [[nodiscard]] virtual Status open() = 0;
  [[nodiscard]] virtual Status info(CameraInfo& out) const = 0;
  // Fills `into.left`/`into.right` (whose buffers the caller set up, sized for info()).
  // Returns timeout when no frame arrived in time, no_device when the camera is gone,
  // end_of_stream for a finished recording.
  [[nodiscard]] virtual Status grab(StereoFrame& into, std::uint32_t timeout_ms) = 0;
  virtual void close() = 0;
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace hc::hal
