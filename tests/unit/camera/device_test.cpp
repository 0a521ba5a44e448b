// tests/unit/camera/device_test.cpp — the dc1394/V4L2 device paths on a machine without a camera; factory wiring.
#include <gtest/gtest.h>

#include <vector>

#include "cli.hpp"
#include "dc1394/dc1394_camera.hpp"
#include "drivers_factory.hpp"
#include "factory_camera.hpp"
#include "fake/fake_backends.hpp"
#include "rectify/rectify.hpp"
#include "support/temp_dir.hpp"
#include "v4l2/v4l2_camera.hpp"

namespace hc::drivers {
namespace {

hal::CameraInfo vga() {
  hal::CameraInfo i;
  i.width = 640;
  i.height = 480;
  i.format = hal::PixelFormat::rgb8;
  i.focal_px = 513.5;
  i.cx_px = 319.5;
  i.cy_px = 239.5;
  i.baseline_mm = 120;
  i.fps = 15;
  return i;
}

// No IEEE1394 card or USB IIDC camera here: open() must say no_device, cleanly and repeatedly
// (the appliance retries it with backoff), and grab() on a closed camera must too.
TEST(CamDevice, Dc1394WithoutCameraReportsNoDevice) {
  Dc1394Options o;
  o.info = vga();
  Dc1394Camera cam(o);
  std::vector<std::uint8_t> l(640 * 480 * 3), r(l.size());
  hal::StereoFrame f;
  f.left = {l.data(), static_cast<std::uint32_t>(l.size()), 640, 480, 640 * 3, hal::PixelFormat::rgb8};
  f.right = {r.data(), static_cast<std::uint32_t>(r.size()), 640, 480, 640 * 3, hal::PixelFormat::rgb8};
  EXPECT_EQ(cam.grab(f, 10), hal::Status::no_device);
  const hal::Status s = cam.open();
  if (s == hal::Status::ok) {
    cam.close();
    GTEST_SKIP() << "an IIDC camera is attached to this machine; the no-device path cannot be checked";
  }
  EXPECT_EQ(s, hal::Status::no_device);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(cam.open(), hal::Status::no_device);
  EXPECT_EQ(cam.grab(f, 10), hal::Status::no_device);
  cam.close();
  cam.close();  // idempotent
  // A GUID that cannot exist is no_device too.
  o.guid = 0x00b09d01deadbeefull;
  Dc1394Camera named(o);
  EXPECT_EQ(named.open(), hal::Status::no_device);
}

TEST(CamDevice, V4l2MissingNodeIsNoDeviceAndNonV4l2NodeIsBadFormat) {
  V4l2Options o;
  o.info = vga();
  o.device = "/dev/hc-no-such-video-node";
  V4l2Camera cam(o);
  EXPECT_EQ(cam.open(), hal::Status::no_device);
  std::vector<std::uint8_t> l(640 * 480 * 3), r(l.size());
  hal::StereoFrame f;
  f.left = {l.data(), static_cast<std::uint32_t>(l.size()), 640, 480, 640 * 3, hal::PixelFormat::rgb8};
  f.right = {r.data(), static_cast<std::uint32_t>(r.size()), 640, 480, 640 * 3, hal::PixelFormat::rgb8};
  EXPECT_EQ(cam.grab(f, 10), hal::Status::no_device);
  o.device = "/dev/null";  // exists, but is not a video device
  V4l2Camera null_cam(o);
  EXPECT_EQ(null_cam.open(), hal::Status::bad_format);
  o.buffers = V4l2Camera::kMaxBuffers + 1;
  V4l2Camera too_many(o);
  EXPECT_EQ(too_many.open(), hal::Status::invalid_argument);
}

}  // namespace
}  // namespace hc::drivers

namespace hc::app {
namespace {

Config board_config(const std::vector<std::string>& sets) {
  Config cfg;
  std::string err;
  EXPECT_TRUE(load_layered_config(std::string(HC_SOURCE_DIR) + "/board/rpi4-bb2", "", sets, cfg, err)) << err;
  return cfg;
}

// The rpi4-bb2 board selects dc1394; the factory builds it and it reports no_device here.
TEST(CamDevice, BoardConfigsSelectEachDriver) {
  drivers::FakeClock clock;
  std::string err;
  Config bb2 = board_config({});
  EXPECT_EQ(bb2.get_str("camera.driver"), "dc1394");
  auto cam = make_camera(bb2, clock, err);
  ASSERT_TRUE(cam) << err;
  EXPECT_STREQ(cam->name(), "dc1394");
  EXPECT_EQ(cam->open(), hal::Status::no_device);

  Config uvc = board_config({"camera.driver=v4l2", "v4l2.device=/dev/hc-no-such-video-node", "v4l2.format=grey"});
  cam = make_camera(uvc, clock, err);
  ASSERT_TRUE(cam) << err;
  EXPECT_STREQ(cam->name(), "v4l2");
  EXPECT_EQ(cam->open(), hal::Status::no_device);

  Config bad;
  EXPECT_FALSE(bad.set_assignment("dc1394.bayer=RGBG", "--set", err));
  EXPECT_FALSE(bad.set_assignment("v4l2.format=mjpeg", "--set", err));
  Config guid = board_config({"dc1394.guid=xyz"});
  EXPECT_FALSE(make_camera(guid, clock, err));
  EXPECT_NE(err.find("dc1394.guid"), std::string::npos);
}

TEST(CamDevice, WrapperKeysBuildTheWrappersOrExplainWhyNot) {
  drivers::FakeClock clock;
  std::string err;
  Config cfg = board_config({"camera.calibration=/nonexistent/stereo.yml"});
  EXPECT_FALSE(make_camera(cfg, clock, err));
  EXPECT_NE(err.find("camera.calibration"), std::string::npos) << err;
  cfg = board_config({"camera.faults=unplug:1"});
  EXPECT_FALSE(make_camera(cfg, clock, err));
  EXPECT_NE(err.find("camera.faults"), std::string::npos) << err;

  // A valid calibration: the wrapped camera reports the rectified geometry.
  drivers::StereoCalibration c;
  c.width = 640;
  c.height = 480;
  c.K1 = {500, 0, 320, 0, 498, 240, 0, 0, 1};
  c.K2 = {505, 0, 318, 0, 503, 242, 0, 0, 1};
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.T = {-110, 0, 0};
  const hc::test::TempDir tmp("hc_cam_device_");
  const std::string path = tmp.file("calib.yml");
  ASSERT_TRUE(drivers::write_calibration(path, c, err)) << err;
  cfg = board_config({"camera.calibration=" + path});
  auto cam = make_camera(cfg, clock, err);
  ASSERT_TRUE(cam) << err;
  hal::CameraInfo info;
  ASSERT_EQ(cam->info(info), hal::Status::ok);
  EXPECT_DOUBLE_EQ(info.focal_px, 498);
  EXPECT_DOUBLE_EQ(info.baseline_mm, 110);
  EXPECT_EQ(cam->open(), hal::Status::no_device);  // still no camera underneath
  cfg = board_config({"camera.calibration=" + path, "camera.width=320", "camera.height=240"});
  EXPECT_FALSE(make_camera(cfg, clock, err));
  EXPECT_NE(err.find("640x480"), std::string::npos) << err;
}

// A paced camera whose frame period is at least camera.timeout_ms would time out on every other
// wait, a camera fault each time; and below 5e-14 frames/s its 1e6 / fps period cast was undefined.
TEST(CamDevice, AFramePeriodLongerThanTheTimeoutIsAConfigurationError) {
  drivers::FakeClock clock;
  std::string err;
  Config cfg;
  EXPECT_FALSE(cfg.set_assignment("camera.fps=1e-20", "--set", err));
  EXPECT_NE(err.find("0 or a number 0.001..240"), std::string::npos) << err;
  for (const char* driver : {"pattern", "sim"}) {
    cfg = board_config({std::string("camera.driver=") + driver, "camera.fps=0.5", "camera.timeout_ms=1000"});
    EXPECT_FALSE(make_camera(cfg, clock, err)) << driver;
    EXPECT_NE(err.find("--set: camera.fps 0.5 paces frames 2000 ms apart"), std::string::npos) << err;
    cfg = board_config({std::string("camera.driver=") + driver, "camera.fps=0.5", "camera.timeout_ms=2001"});
    EXPECT_TRUE(make_camera(cfg, clock, err)) << driver << ": " << err;
    cfg = board_config({std::string("camera.driver=") + driver, "camera.fps=0", "camera.timeout_ms=10"});
    EXPECT_TRUE(make_camera(cfg, clock, err)) << driver << ": " << err;
  }
}

}  // namespace
}  // namespace hc::app
