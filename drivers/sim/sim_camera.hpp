// drivers/sim/sim_camera.hpp — the simulated atrium as a StereoCamera (the host-sim board's camera).
#pragma once
#include <memory>

#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "sim/scene.hpp"

namespace hc::drivers::sim {

// Renders the scenario's atrium into the caller's buffers, RGB8 (or gray8 when info.format says so).
// Geometry: `info` (width, height, focal_px, cx, cy, baseline_mm, fps) decides the image; the
// scenario decides the scene, mount, people and light. Paced at info.fps on `clock` (0 = as fast
// as grab() is called; simulated time still advances 1/30 s per frame). A finite scenario ends
// with end_of_stream after `frames` frames, or starts again at frame 0 when `loop`.
// open() allocates every buffer (the Scene is held by pointer so the object is small); grab()
// allocates nothing. Thread safety: one thread.
class SimCamera final : public hal::StereoCamera {
 public:
  SimCamera(Scenario scenario, const hal::CameraInfo& info, std::uint64_t seed, bool loop, hal::Clock& clock)
      : sc_(std::move(scenario)), info_(info), seed_(seed), loop_(loop), clock_(clock) {}
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override {
    out = info_;
    return hal::Status::ok;
  }
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override { opened_ = false; }
  const char* name() const override { return "sim"; }

  // false: never sleep (tools rendering to disk); the scene still steps 1/fps per frame.
  void set_paced(bool on) { paced_ = on; }
  // The scene behind the last grab() (truth, events, zones); nullptr before open().
  Scene* scene() { return scene_.get(); }
  const std::string& last_error() const { return error_; }

 private:
  Scenario sc_;
  hal::CameraInfo info_;
  std::uint64_t seed_;
  bool loop_;
  hal::Clock& clock_;
  std::unique_ptr<Scene> scene_;
  bool opened_ = false;
  bool first_ = true;
  bool paced_ = true;
  std::uint32_t sequence_ = 0;
  std::uint64_t next_due_us_ = 0;
  std::string error_;
};

}  // namespace hc::drivers::sim
