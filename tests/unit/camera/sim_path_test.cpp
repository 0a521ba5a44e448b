// tests/unit/camera/sim_path_test.cpp — rectify(distort(simulator)) against the simulator's rectified frames; faults over replay.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "appliance.hpp"
#include "cli.hpp"
#include "drivers_factory.hpp"
#include "factory_camera.hpp"
#include "fake/fake_backends.hpp"
#include "faulty/faulty_camera.hpp"
#include "pattern/pattern_camera.hpp"
#include "rectify/rectify.hpp"
#include "replay/replay_camera.hpp"
#include "replay/replay_writer.hpp"
#include "sim/scenario.hpp"
#include "support/temp_dir.hpp"

namespace hc::app {
namespace {

using Bytes = std::vector<std::uint8_t>;

Config sim_config(const std::vector<std::string>& extra) {
  Config cfg;
  std::string err;
  std::vector<std::string> sets = {"camera.driver=sim", "camera.width=320", "camera.height=240",
                                   "camera.focal_px=256.75", "camera.cx=159.5", "camera.cy=119.5",
                                   "camera.fps=0", "sim.seed=7"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  EXPECT_TRUE(load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", sets, cfg, err)) << err;
  return cfg;
}

struct Frame {
  Bytes l, r;
  hal::StereoFrame f;
  explicit Frame(int w, int h) : l(static_cast<std::size_t>(w) * h * 3), r(l.size()) {
    f.left = {l.data(), static_cast<std::uint32_t>(l.size()), static_cast<std::uint16_t>(w), static_cast<std::uint16_t>(h),
              static_cast<std::uint32_t>(w * 3), hal::PixelFormat::rgb8};
    f.right = {r.data(), static_cast<std::uint32_t>(r.size()), static_cast<std::uint16_t>(w), static_cast<std::uint16_t>(h),
               static_cast<std::uint32_t>(w * 3), hal::PixelFormat::rgb8};
  }
};

// Mean and 99th-percentile absolute difference over the central 80 % of the image.
void diff_stats(const Bytes& a, const Bytes& b, int w, int h, double& mean, int& p99) {
  std::vector<int> d;
  for (int y = h / 10; y < h - h / 10; ++y)
    for (int x = w / 10; x < w - w / 10; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3 + c;
        d.push_back(std::abs(a[i] - b[i]));
      }
  double s = 0;
  for (int v : d) s += v;
  mean = s / static_cast<double>(d.size());
  std::sort(d.begin(), d.end());
  p99 = d[d.size() * 99 / 100];
}

// Two passes of a 5x5 box filter (RGB8), edges clamped: keeps the image geometry, removes the
// pixel-scale texture whose resampling error would hide a geometric misalignment.
Bytes smooth(const Bytes& in, int w, int h) {
  Bytes a = in, b(in.size());
  for (int pass = 0; pass < 2; ++pass) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          int s = 0;
          for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
              const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
              s += a[(static_cast<std::size_t>(yy) * w + xx) * 3 + c];
            }
          b[(static_cast<std::size_t>(y) * w + x) * 3 + c] = static_cast<std::uint8_t>((s + 12) / 25);
        }
    a.swap(b);
  }
  return a;
}

// The simulator renders rectified images with known geometry. Wrapped with camera.distort_calib
// it delivers what real lenses with that calibration would; camera.calibration must give the
// simulator's own frames back (interpolation error only).
TEST(CamSimPath, RectifiedDistortedSimulatorMatchesSimulatorGroundTruth) {
  const int w = 320, h = 240;
  hc::drivers::StereoCalibration c;
  c.width = w;
  c.height = h;
  c.K1 = {258.0, 0, 161.0, 0, 256.75, 118.0, 0, 0, 1};  // the smaller fy = the simulator's focal length
  c.K2 = {259.5, 0, 157.5, 0, 258.0, 121.5, 0, 0, 1};
  c.D1 = {-0.22, 0.06, 0.0008, -0.0005, 0, 0, 0, 0};
  c.D2 = {-0.19, 0.045, -0.0004, 0.0006, 0, 0, 0, 0};
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.R.data()) =
      (Eigen::AngleAxisd(0.015, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.01, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  c.T = {-120.0, 0.8, -1.2};
  std::string err;
  const hc::test::TempDir tmp("hc_cam_sim_");
  const std::string path = tmp.file("calib.yml");
  ASSERT_TRUE(hc::drivers::write_calibration(path, c, err)) << err;
  // The built-in atrium without sensor noise: noise is independent per pixel and would measure
  // the interpolation's smoothing, not the geometry.
  const std::string scen = tmp.file("scenario.txt");
  {
    std::FILE* f = std::fopen(scen.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(hc::drivers::sim::builtin_scenario_text(), f);
    std::fputs("noise = 0\n", f);
    std::fclose(f);
  }
  hc::drivers::FakeClock clock;

  Config plain = sim_config({"sim.scenario=" + scen});
  auto truth = make_camera(plain, clock, err);
  ASSERT_TRUE(truth) << err;
  Config wrapped_cfg = sim_config({"sim.scenario=" + scen, "camera.distort_calib=" + path, "camera.calibration=" + path});
  auto cam = make_camera(wrapped_cfg, clock, err);  // make_camera applies the camera.* wrappers
  ASSERT_TRUE(cam) << err;
  Config raw_cfg = sim_config({"sim.scenario=" + scen, "camera.distort_calib=" + path});
  auto raw = make_camera(raw_cfg, clock, err);
  ASSERT_TRUE(raw) << err;
  ASSERT_EQ(truth->open(), hal::Status::ok);
  ASSERT_EQ(cam->open(), hal::Status::ok);
  ASSERT_EQ(raw->open(), hal::Status::ok);
  hal::CameraInfo ti, ci;
  ASSERT_EQ(truth->info(ti), hal::Status::ok);
  ASSERT_EQ(cam->info(ci), hal::Status::ok);
  EXPECT_NEAR(ci.focal_px, ti.focal_px, 1e-9);
  EXPECT_NEAR(ci.cx_px, ti.cx_px, 1e-9);
  EXPECT_NEAR(ci.cy_px, ti.cy_px, 1e-9);

  Frame a(w, h), b(w, h), r(w, h);
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(truth->grab(a.f, 100), hal::Status::ok);
    ASSERT_EQ(cam->grab(b.f, 100), hal::Status::ok);
    ASSERT_EQ(raw->grab(r.f, 100), hal::Status::ok);
  }
  // Pixel for pixel: what is left is the resampling error of two bilinear warps of a texture
  // with detail at the pixel scale (measured: mean 3.2 grey levels; the unrectified frames 14.6; the
  // camera wrapped twice by mistake, four warps: 4.3, smoothed 0.42, which the bounds below reject).
  double mean_l = 0, mean_r = 0, mean_raw = 0;
  int p99_l = 0, p99_r = 0, p99_raw = 0;
  diff_stats(a.l, b.l, w, h, mean_l, p99_l);
  diff_stats(a.r, b.r, w, h, mean_r, p99_r);
  diff_stats(a.l, r.l, w, h, mean_raw, p99_raw);
  EXPECT_LT(mean_l, 4.5);
  EXPECT_LT(mean_r, 4.5);
  EXPECT_GT(mean_raw, 2.5 * mean_l) << "the distorted frames must differ from the truth (else the test proves nothing)";
  // Geometry: after the same smoothing of both, a misalignment of a fraction of a pixel would
  // show on every edge; the rectified frames must match the truth closely, the raw ones must not.
  double sm_l = 0, sm_r = 0, sm_raw = 0;
  int sp_l = 0, sp_r = 0, sp_raw = 0;
  diff_stats(smooth(a.l, w, h), smooth(b.l, w, h), w, h, sm_l, sp_l);
  diff_stats(smooth(a.r, w, h), smooth(b.r, w, h), w, h, sm_r, sp_r);
  diff_stats(smooth(a.l, w, h), smooth(r.l, w, h), w, h, sm_raw, sp_raw);
  EXPECT_LT(sm_l, 0.35) << "p99 " << sp_l;
  EXPECT_LT(sm_r, 0.35) << "p99 " << sp_r;
  EXPECT_GT(sm_raw, 4.0 * sm_l);
  std::printf("rectify(distort(sim)) vs sim, central 80%%: mean |diff| left %.2f right %.2f (p99 %d, %d), unrectified "
              "%.2f (p99 %d); smoothed: left %.2f right %.2f (p99 %d, %d), unrectified %.2f (p99 %d)\n",
              mean_l, mean_r, p99_l, p99_r, mean_raw, p99_raw, sm_l, sm_r, sp_l, sp_r, sm_raw, sp_raw);
}

// The fault test over the replay driver: a recorded clip, looped, unplugged and stalled
// repeatedly through the appliance; every fault is detected and counting resumes.
TEST(CamSimPath, FaultsOverTheReplayDriver) {
  const hc::test::TempDir tmp("hc_cam_replay_");  // first: outlives the appliance below
  const std::string dir = tmp.file("replay");
  hal::CameraInfo info;
  info.width = 160;
  info.height = 120;
  info.format = hal::PixelFormat::gray8;
  info.focal_px = 128.4;
  info.cx_px = 79.5;
  info.cy_px = 59.5;
  info.baseline_mm = 120;
  info.fps = 15;
  hc::drivers::FakeClock clock;
  {
    hc::drivers::PatternCamera pc(info, clock);
    ASSERT_EQ(pc.open(), hal::Status::ok);
    hc::drivers::ReplayWriter wr;
    std::string err;
    ASSERT_TRUE(wr.open(dir, info, err)) << err;
    Bytes l(160 * 120), r(l.size());
    hal::StereoFrame f;
    f.left = {l.data(), static_cast<std::uint32_t>(l.size()), 160, 120, 160, hal::PixelFormat::gray8};
    f.right = {r.data(), static_cast<std::uint32_t>(r.size()), 160, 120, 160, hal::PixelFormat::gray8};
    for (int i = 0; i < 8; ++i) {
      ASSERT_EQ(pc.grab(f, 100), hal::Status::ok);
      ASSERT_TRUE(wr.write_frame(f, err)) << err;
    }
  }
  Config cfg;
  std::string err;
  ASSERT_TRUE(load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "",
                                  {"camera.driver=replay", "replay.dir=" + dir, "replay.loop=true", "replay.realtime=false",
                                   "camera.width=160", "camera.height=120", "camera.format=gray8", "camera.fps=15",
                                   "camera.focal_px=128.4", "camera.cx=79.5", "camera.cy=59.5", "run.max_disparity=16",
                                   "status.enabled=false", "modbus.tcp.port=0", "console.device=none", "gpio.driver=null",
                                   "storage.dir=" + dir + "-state", "camera.faults=unplug:5:600,stall:5:1500",
                                   "camera.faults_repeat=true"},
                                  cfg, err))
      << err;
  auto cam = make_camera(cfg, clock, err);
  ASSERT_TRUE(cam) << err;
  Appliance app;
  ASSERT_TRUE(app.init(cfg, err, std::move(cam), &clock)) << err;
  int recoveries = 0;
  bool was = false;
  std::uint32_t frames = 0;
  for (int i = 0; i < 20000 && recoveries < 100; ++i) {
    if (app.step() == StepResult::frame) ++frames;
    const bool f = (app.status_bits() & kStatusCameraFault) != 0;
    if (was && !f) ++recoveries;
    was = f;
  }
  EXPECT_EQ(recoveries, 100);
  EXPECT_EQ(app.faults().camera_disconnects, 50u);
  EXPECT_EQ(app.faults().camera_timeouts, 50u);
  EXPECT_GE(frames, 100u * 5u);
  app.shutdown();
}

}  // namespace
}  // namespace hc::app
