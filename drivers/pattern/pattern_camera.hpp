// drivers/pattern/pattern_camera.hpp — a synthetic stereo test pattern: textured backdrop, one moving block in front.
#pragma once
#include "hal/camera.hpp"
#include "hal/clock.hpp"

namespace hc::drivers {

// Bring-up and wiring checks without a camera: a fixed random-dot backdrop at disparity
// `backdrop_disparity_px` and a block at `block_disparity_px` sweeping left to right.
// Paced to info.fps on `clock` (0 = as fast as grab() is called).
class PatternCamera final : public hal::StereoCamera {
 public:
  PatternCamera(const hal::CameraInfo& info, hal::Clock& clock) : info_(info), clock_(clock) {}
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override {
    out = info_;
    return hal::Status::ok;
  }
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override {}
  const char* name() const override { return "pattern"; }

  static constexpr int backdrop_disparity_px = 4;
  static constexpr int block_disparity_px = 24;

 private:
  static std::uint8_t texture(int x, int y);
  hal::CameraInfo info_;
  hal::Clock& clock_;
  std::uint32_t sequence_ = 0;
  std::uint64_t next_due_us_ = 0;
};

}  // namespace hc::drivers
