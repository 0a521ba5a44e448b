// drivers/sim/sim_camera.cpp — paces the simulated atrium and renders one stereo frame per grab().
#include "sim/sim_camera.hpp"

namespace hc::drivers::sim {

hal::Status SimCamera::open() {
  if (!scene_) {
    scene_ = std::make_unique<Scene>();
    if (!scene_->init(sc_, info_, seed_ != 0 ? seed_ : sc_.seed, error_)) {
      scene_.reset();
      return hal::Status::invalid_argument;
    }
  } else {
    scene_->reset();  // reopen after a fault: same buffers, the scenario starts again
  }
  opened_ = true;
  first_ = true;
  sequence_ = 0;
  next_due_us_ = clock_.now_us();
  return hal::Status::ok;
}

hal::Status SimCamera::grab(hal::StereoFrame& f, std::uint32_t timeout_ms) {
  if (!opened_ || !scene_) return hal::Status::no_device;
  const std::uint32_t row = static_cast<std::uint32_t>(info_.width) * hal::bytes_per_pixel(info_.format);
  const std::uint32_t h = info_.height;
  for (hal::ImageBuffer* b : {&f.left, &f.right}) {
    if (b->data == nullptr || b->stride_bytes < row || b->capacity_bytes < b->stride_bytes * (h - 1u) + row)
      return hal::Status::no_space;
    b->format = info_.format;
  }
  if (paced_ && info_.fps > 0) {
    const std::uint64_t now = clock_.now_us();
    if (next_due_us_ > now) {
      if (next_due_us_ - now > static_cast<std::uint64_t>(timeout_ms) * 1000u) {
        clock_.sleep_us(static_cast<std::uint64_t>(timeout_ms) * 1000u);
        return hal::Status::timeout;
      }
      clock_.sleep_us(next_due_us_ - now);
    }
    next_due_us_ += static_cast<std::uint64_t>(1e6 / info_.fps);
  }
  if (!first_) {
    if (sc_.frames > 0 && scene_->frame() + 1 >= sc_.frames) {
      if (!loop_) return hal::Status::end_of_stream;
      scene_->reset();
    } else {
      scene_->step();
    }
  }
  first_ = false;
  scene_->render(f.left, f.right);
  f.timestamp_us = clock_.now_us();
  f.sequence = sequence_++;
  f.dropped = 0;
  return hal::Status::ok;
}

}  // namespace hc::drivers::sim
