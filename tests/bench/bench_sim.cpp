// tests/bench/bench_sim.cpp — simulator render rate at 640x480 (goal >= 30 frames/s on one core) vs OpenCV PNG encoding.
//
// usage: hc_bench_sim [--frames N]   (default 150 frames per scenario, after 5 warm-up frames)
// Renders shipped scenarios through SimCamera::grab() (both images, no truth maps, no pacing) on
// this one thread, and as a peer measured in the same run encodes the same left images with
// cv::imencode(".png") — the cost a replay directory pays per frame anyway.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sim/sim_camera.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct NoClock final : hc::hal::Clock {
  std::uint64_t now_us() const override { return 0; }
  void sleep_us(std::uint64_t) override {}
  std::int32_t local_seconds_of_day() const override { return -1; }
};

}  // namespace

int main(int argc, char** argv) {
  int frames = 150;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--frames") == 0) frames = std::atoi(argv[i + 1]);
  if (frames < 1) frames = 1;
  const char* names[] = {"endless", "both_floors", "dense"};
  bool all_ok = true;
  std::printf("%-12s %8s %7s %12s %12s %8s\n", "scenario", "size", "people", "render fps", "png-enc fps", "ratio");
  for (const char* name : names) {
    hc::drivers::sim::Scenario sc;
    std::string err;
    const std::string path = std::string(HC_SOURCE_DIR) + "/board/host-sim/scenarios/" + name + ".ini";
    if (!hc::drivers::sim::load_scenario(path, sc, err)) {
      std::printf("bench_sim: %s\n", err.c_str());
      return 1;
    }
    hc::hal::CameraInfo info;
    info.width = 640;
    info.height = 480;
    info.focal_px = 513.5;
    info.cx_px = 319.5;
    info.cy_px = 239.5;
    info.baseline_mm = 120;
    info.fps = 15;
    sc.frames = 0;
    NoClock clock;
    hc::drivers::sim::SimCamera cam(sc, info, 0, true, clock);
    cam.set_paced(false);
    if (cam.open() != hc::hal::Status::ok) {
      std::printf("bench_sim: %s\n", cam.last_error().c_str());
      return 1;
    }
    std::vector<std::uint8_t> l(640 * 480 * 3), r(l.size());
    hc::hal::StereoFrame f;
    f.left = hc::hal::ImageBuffer{l.data(), static_cast<std::uint32_t>(l.size()), 640, 480, 1920, hc::hal::PixelFormat::rgb8};
    f.right = f.left;
    f.right.data = r.data();
    for (int i = 0; i < 5; ++i)
      if (cam.grab(f, 100) != hc::hal::Status::ok) return 1;
    int people = 0;
    const auto t0 = Clock::now();
    for (int i = 0; i < frames; ++i) {
      if (cam.grab(f, 100) != hc::hal::Status::ok) return 1;
      people += cam.scene()->active_people();
    }
    const double render_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<uchar> png;
    const int enc_frames = frames < 30 ? frames : 30;
    const auto t1 = Clock::now();
    for (int i = 0; i < enc_frames; ++i) {
      cv::Mat m(480, 640, CV_8UC3, l.data());
      cv::imencode(".png", m, png, {cv::IMWRITE_PNG_COMPRESSION, 1});
    }
    const double enc_s = std::chrono::duration<double>(Clock::now() - t1).count();
    const double fps = frames / render_s, enc_fps = enc_frames / enc_s;
    std::printf("%-12s %8s %7.1f %12.1f %12.1f %8.2f%s\n", name, "640x480", static_cast<double>(people) / frames, fps,
                enc_fps, fps / enc_fps, fps >= 30 ? "" : "   BELOW the 30 fps goal");
    all_ok = all_ok && fps >= 30;
  }
  std::printf("goal: >= 30 stereo frames/s at 640x480 on one core: %s\n", all_ok ? "met" : "NOT met");
  return all_ok ? 0 : 1;
}
