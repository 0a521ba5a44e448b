// app/drivers_factory.cpp — builds the HAL backends a configuration selects.
#include "drivers_factory.hpp"

#include <cstdio>

#include "factory_camera.hpp"

#include "linux/watchdogs.hpp"
#include "null/null_backends.hpp"
#include "pattern/pattern_camera.hpp"

namespace hc::app {

hal::CameraInfo camera_info_from_config(const Config& cfg) {
  hal::CameraInfo info;
  info.width = static_cast<std::uint16_t>(cfg.get_int("camera.width"));
  info.height = static_cast<std::uint16_t>(cfg.get_int("camera.height"));
  info.format = cfg.get_str("camera.format") == "gray8" ? hal::PixelFormat::gray8 : hal::PixelFormat::rgb8;
  info.focal_px = cfg.get_real("camera.focal_px");
  info.cx_px = cfg.get_real("camera.cx");
  info.cy_px = cfg.get_real("camera.cy");
  info.baseline_mm = cfg.get_real("camera.baseline_mm");
  info.fps = cfg.get_real("camera.fps");
  return info;
}

std::unique_ptr<hal::StereoCamera> make_camera(const Config& cfg, hal::Clock& clock, std::string& err) {
  const std::string& d = cfg.get_str("camera.driver");
  // The pattern and simulated cameras wait out camera.fps's period; one at least camera.timeout_ms
  // long would make every wait a timeout (a camera fault), so it is a configuration error.
  const double fps = cfg.get_real("camera.fps");
  const long long timeout_ms = cfg.get_int("camera.timeout_ms");
  if ((d == "pattern" || d == "sim") && fps > 0 && 1000.0 / fps >= static_cast<double>(timeout_ms)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "camera.fps %g paces frames %.0f ms apart, not less than camera.timeout_ms %lld",
                  fps, 1000.0 / fps, timeout_ms);
    err = cfg.origin_of("camera.fps") + ": " + buf;
    return nullptr;
  }
  // The real-camera factories apply the camera.* wrappers themselves; these get them here.
  auto wrapped = [&](std::unique_ptr<hal::StereoCamera> cam) {
    return cam ? wrap_camera(std::move(cam), cfg, clock, err) : nullptr;
  };
  if (d == "pattern") return wrapped(std::make_unique<drivers::PatternCamera>(camera_info_from_config(cfg), clock));
  if (d == "null") return wrapped(std::make_unique<drivers::NullCamera>());
  if (d == "sim") return wrapped(make_sim_camera(cfg, clock, err));
  if (d == "replay") return wrapped(make_replay_camera(cfg, clock, err));
  if (d == "dc1394") return make_dc1394_camera(cfg, clock, err);
  if (d == "v4l2") return make_v4l2_camera(cfg, clock, err);
  err = "camera.driver '" + d + "' is not known";
  return nullptr;
}

std::unique_ptr<hal::Watchdog> make_watchdog(const Config& cfg, std::string& err) {
  const std::string& d = cfg.get_str("watchdog.driver");
  if (d == "systemd") return std::make_unique<drivers::SystemdWatchdog>();
  if (d == "dev") return std::make_unique<drivers::DevWatchdog>(cfg.get_str("watchdog.device"));
  if (d == "none") return std::make_unique<drivers::NullWatchdog>();
  err = "watchdog.driver '" + d + "' is not known";
  return nullptr;
}

}  // namespace hc::app
