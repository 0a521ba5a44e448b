// drivers/v4l2/v4l2_camera.hpp — UVC stereo cameras that deliver both views side by side in one V4L2 frame.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "hal/camera.hpp"

namespace hc::drivers {

enum class V4l2Format : std::uint8_t { yuyv, grey };

struct V4l2Options {
  std::string device = "/dev/video0";
  V4l2Format format = V4l2Format::yuyv;
  int buffers = 4;          // mmap ring, set up at open() and requeued
  bool swap_views = false;  // true: the LEFT half of the frame is the RIGHT camera
  hal::CameraInfo info;     // per-view width/height (the device frame is 2 * width wide), format, fps
};

// open(): opens the node (missing node or ENODEV = no_device, EACCES = io_error), checks it
// streams, sets (2 * width) x height in the chosen format (a device that answers with another
// size or format = bad_format), asks for the frame rate, maps `buffers` buffers and starts
// streaming. grab(): poll up to timeout_ms, dequeue, split into the caller's two views, requeue.
// Frames the driver flags as errors are requeued and reported as timeout. Timestamps and
// sequence numbers are the driver's; `dropped` comes from sequence gaps. No allocation in grab().
class V4l2Camera final : public hal::StereoCamera {
 public:
  static constexpr int kMaxBuffers = 16;  // more requested = invalid_argument
  explicit V4l2Camera(const V4l2Options& opt) : opt_(opt) {}
  ~V4l2Camera() override { close(); }
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override {
    out = opt_.info;
    return hal::Status::ok;
  }
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override;
  const char* name() const override { return "v4l2"; }
  std::uint32_t error_frames() const { return error_frames_; }

 private:
  struct Mapped {
    void* start = nullptr;
    std::size_t length = 0;
  };
  V4l2Options opt_;
  int fd_ = -1;
  bool streaming_ = false;
  int n_buffers_ = 0;
  std::array<Mapped, kMaxBuffers> bufs_{};
  std::uint32_t bytes_per_line_ = 0;
  std::uint32_t last_sequence_ = 0;
  bool have_sequence_ = false;
  std::uint32_t error_frames_ = 0;
};

}  // namespace hc::drivers
