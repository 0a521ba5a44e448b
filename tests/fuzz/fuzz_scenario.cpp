// tests/fuzz/fuzz_scenario.cpp — arbitrary text as a simulator scenario (parse_scenario), then a few frames of the scene it describes.
// Invariants: a failed parse says "ORIGIN:LINE: why" (or "ORIGIN: why" for the whole-file checks);
// a parsed scenario has every value inside the range docs/sim.md gives (finite numbers, at most
// 8 lines and zones, min <= max); the simulator then opens on it (geometry scaled down to at most
// 80 x 60 like `headcount sim` would take it, so a frame is cheap) and renders three frames.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fake/fake_backends.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_camera.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_scenario: %s %s\n", what, detail.c_str());
  std::abort();
}

void in(double v, double lo, double hi, const char* name) {
  if (!std::isfinite(v) || v < lo || v > hi) fail("value out of its documented range:", name + (" = " + std::to_string(v)));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hc::drivers::sim::Scenario sc;
  std::string err;
  if (!hc::drivers::sim::parse_scenario(text, "fuzz.ini", sc, err)) {
    if (err.compare(0, 9, "fuzz.ini:") != 0 || err.size() < 12) fail("error without its origin:", err);
    return 0;
  }
  in(sc.width, 16, 4096, "width");
  in(sc.height, 16, 4096, "height");
  in(sc.fps, 0, 240, "fps");
  in(sc.focal_px, 0, 100000, "focal_px");
  in(sc.cx, -10000, 10000, "cx");
  in(sc.cy, -10000, 10000, "cy");
  in(sc.baseline_mm, 1, 10000, "baseline_mm");
  in(sc.mount_height_mm, 4500, 20000, "mount_height_mm");
  in(sc.tilt_deg, 10, 80, "tilt_deg");
  in(sc.arrival_per_min, 0, 2000, "arrival_per_min");
  in(sc.initial_people, 0, 64, "initial_people");
  for (double wgt : sc.route_weights) in(wgt, 0, 1e308, "route_weights");
  in(sc.group_prob, 0, 1, "group_prob");
  in(sc.dwell_prob, 0, 1, "dwell_prob");
  in(sc.dwell_min_s, 0, sc.dwell_max_s, "dwell_s");
  in(sc.dwell_max_s, 0, 3600, "dwell_s");
  in(sc.uturn_prob, 0, 1, "uturn_prob");
  in(sc.speed_min_mps, 0.1, sc.speed_max_mps, "speed_mps");
  in(sc.speed_max_mps, 0.1, 5, "speed_mps");
  in(sc.height_min_mm, 800, sc.height_max_mm, "height_mm");
  in(sc.height_max_mm, 800, 2200, "height_mm");
  in(sc.sun_elevation_deg, 15, 90, "sun_elevation_deg");
  in(sc.sun_azimuth_deg, -360, 360, "sun_azimuth_deg");
  in(sc.sun_strength, 0, 4, "sun_strength");
  in(sc.ambient, 0.02, 4, "ambient");
  in(sc.shadow_strength, 0, 1, "shadow_strength");
  in(sc.shadow_softness_mm, 1, 1000, "shadow_softness_mm");
  in(sc.drift, 0, 0.5, "drift");
  in(sc.drift_period_s, 1, 100000, "drift_period_s");
  in(sc.noise, 0, 40, "noise");
  for (const auto& g : sc.gain_steps) in(g.gain, 0.1, 4, "gain_steps");
  if (sc.lines.size() > 8 || sc.zones.size() > 8) fail("more than 8 lines or zones");
  for (const auto& l : sc.lines) {
    in(l.from.x_mm, -1e308, 1e308, "line.from");
    in(l.from.y_mm, -1e308, 1e308, "line.from");
    in(l.to.x_mm, -1e308, 1e308, "line.to");
    in(l.to.y_mm, -1e308, 1e308, "line.to");
  }
  for (const auto& z : sc.zones) {
    in(z.x0_mm, -1e308, z.x1_mm, "zone.rect");
    in(z.y0_mm, -1e308, z.y1_mm, "zone.rect");
  }

  // The scene, at a small image size (as `headcount sim` derives the camera from the scenario).
  hc::hal::CameraInfo info;
  info.width = static_cast<std::uint16_t>(sc.width < 80 ? sc.width : 80);
  info.height = static_cast<std::uint16_t>(sc.height < 60 ? sc.height : 60);
  const double scale = static_cast<double>(info.width) / sc.width;
  info.format = size > 0 && (data[0] & 1) ? hc::hal::PixelFormat::gray8 : hc::hal::PixelFormat::rgb8;
  info.focal_px = (sc.focal_px > 0 ? sc.focal_px : 513.5 * sc.width / 640.0) * scale;
  info.cx_px = sc.cx >= 0 ? sc.cx * scale : (info.width - 1) / 2.0;
  info.cy_px = sc.cy >= 0 ? sc.cy * scale : (info.height - 1) / 2.0;
  info.baseline_mm = sc.baseline_mm;
  info.fps = sc.fps;
  hc::drivers::FakeClock clock;
  hc::drivers::sim::SimCamera cam(sc, info, 0, true, clock);
  cam.set_paced(false);
  if (cam.open() != hc::hal::Status::ok) {
    if (cam.last_error().empty()) fail("the simulator refused the scenario without a message");
    return 0;
  }
  const std::uint32_t bpp = hc::hal::bytes_per_pixel(info.format);
  const std::size_t bytes = static_cast<std::size_t>(info.width) * info.height * bpp;
  std::vector<std::uint8_t> l(bytes), r(bytes);
  hc::hal::StereoFrame f;
  f.left = {l.data(), static_cast<std::uint32_t>(bytes), info.width, info.height, info.width * bpp, info.format};
  f.right = {r.data(), static_cast<std::uint32_t>(bytes), info.width, info.height, info.width * bpp, info.format};
  for (int i = 0; i < 3; ++i) {
    const hc::hal::Status s = cam.grab(f, 100);
    if (s != hc::hal::Status::ok && s != hc::hal::Status::end_of_stream) fail("grab failed:", hc::hal::to_string(s));
  }
  return 0;
}
