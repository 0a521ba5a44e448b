// tests/unit/io/tiny_appliance.hpp — a 64x48 appliance on a fake camera with no outputs, for the console's tests and fuzzer.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "appliance.hpp"
#include "cli.hpp"
#include "fake/fake_backends.hpp"

namespace hc::test {

// The host-sim board with status, console, Modbus TCP, storage and GPIO off, a 64x48 grey-80 fake
// camera, stepped 3 frames. nullptr (and err) when the configuration or init() fails.
inline std::unique_ptr<hc::app::Appliance> make_tiny_appliance(hc::drivers::FakeClock& clock, std::string& err) {
  hc::app::Config cfg;
  const std::vector<std::string> sets = {"status.enabled=false", "console.device=none", "modbus.tcp.port=0",
                                         "storage.dir=", "gpio.driver=null", "camera.width=64", "camera.height=48",
                                         "camera.focal_px=51.35", "camera.cx=31.5", "camera.cy=23.5",
                                         "run.max_disparity=16"};
  if (!hc::app::load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", sets, cfg, err)) return nullptr;
  hc::hal::CameraInfo info;
  info.width = 64;
  info.height = 48;
  info.format = hc::hal::PixelFormat::rgb8;
  info.focal_px = 51.35;
  info.cx_px = 31.5;
  info.cy_px = 23.5;
  info.baseline_mm = 120;
  auto cam = std::make_unique<hc::drivers::FakeCamera>(info);
  for (int i = 0; i < 3; ++i)
    cam->frames.emplace_back(std::vector<std::uint8_t>(64 * 48 * 3, 80), std::vector<std::uint8_t>(64 * 48 * 3, 80));
  auto app = std::make_unique<hc::app::Appliance>();
  if (!app->init(cfg, err, std::move(cam), &clock)) return nullptr;
  for (int i = 0; i < 3; ++i) app->step();
  return app;
}

}  // namespace hc::test
