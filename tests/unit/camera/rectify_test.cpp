// tests/unit/camera/rectify_test.cpp — Bouguet rectification and remap against analytic ground truth.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <future>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "fake/fake_backends.hpp"
#include "rectify/rectify.hpp"
#include "rectify/rectify_camera.hpp"
#include "support/temp_dir.hpp"

namespace hc::drivers {
namespace {

using Mat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
Mat3 M(const std::array<double, 9>& a) { return Eigen::Map<const Mat3>(a.data()); }

// A calibration with known small rotation, different focal lengths and known distortion.
StereoCalibration test_calibration(int w, int h, bool distort, bool rotate) {
  StereoCalibration c;
  c.width = w;
  c.height = h;
  const double s = w / 640.0;
  c.K1 = {520 * s, 0, 322 * s, 0, 518 * s, 236 * s, 0, 0, 1};
  c.K2 = {515 * s, 0, 317 * s, 0, 514 * s, 243 * s, 0, 0, 1};
  if (distort) {
    c.D1 = {-0.20, 0.05, 0.001, -0.0008, 0, 0, 0, 0};
    c.D2 = {-0.18, 0.04, -0.0006, 0.0005, 0.002, 0, 0, 0};
  }
  Mat3 R = Mat3::Identity();
  if (rotate) {
    R = (Eigen::AngleAxisd(0.020, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.012, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(0.008, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
  }
  Eigen::Map<Mat3>(c.R.data()) = R;
  c.T = {-119.0, 1.5, -2.0};  // mm: camera 2 sits ~12 cm to the right of camera 1
  return c;
}

// Analytic projection of a 3D point (camera-1 coordinates, mm) into raw camera `which`.
Eigen::Vector2d project_raw(const StereoCalibration& c, int which, const Eigen::Vector3d& X1) {
  Eigen::Vector3d X = X1;
  if (which == 1) X = M(c.R) * X1 + Eigen::Vector3d(c.T[0], c.T[1], c.T[2]);
  const auto& K = which == 0 ? c.K1 : c.K2;
  double xd = 0, yd = 0;
  distort_point(which == 0 ? c.D1 : c.D2, X.x() / X.z(), X.y() / X.z(), xd, yd);
  return {K[0] * xd + K[1] * yd + K[2], K[4] * yd + K[5]};
}

TEST(CamRectify, RotationsShareOrientationAndAlignBaselineWithX) {
  const StereoCalibration c = test_calibration(640, 480, true, true);
  Rectification r;
  std::string err;
  ASSERT_TRUE(compute_rectification(c, r, err)) << err;
  const Mat3 R1 = M(r.R1), R2 = M(r.R2), R = M(c.R);
  EXPECT_LT((R1 * R1.transpose() - Mat3::Identity()).norm(), 1e-12);
  EXPECT_LT((R2 * R2.transpose() - Mat3::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R1.determinant(), 1.0, 1e-12);
  // Both rectified cameras have one orientation: R2 * R = R1.
  EXPECT_LT((R2 * R - R1).norm(), 1e-12);
  // Camera 2 sits on the rectified x axis at +|T| (Y2 = Y1 + R2 T, R2 T = (-|T|, 0, 0)).
  const Eigen::Vector3d t = R2 * Eigen::Vector3d(c.T[0], c.T[1], c.T[2]);
  const double b = std::sqrt(119.0 * 119.0 + 1.5 * 1.5 + 2.0 * 2.0);
  EXPECT_NEAR(t.x(), -b, 1e-9);
  EXPECT_NEAR(t.y(), 0, 1e-9);
  EXPECT_NEAR(t.z(), 0, 1e-9);
  EXPECT_NEAR(r.baseline, b, 1e-9);
  EXPECT_DOUBLE_EQ(r.focal_px, 514.0);  // the smaller fy
  EXPECT_DOUBLE_EQ(r.cx_px, 319.5);
  EXPECT_DOUBLE_EQ(r.cy_px, 239.5);
  // The rectifying rotation is split evenly: each camera turns by about half of R's angle.
  const double a = Eigen::AngleAxisd(R).angle();
  EXPECT_GT(Eigen::AngleAxisd(R1).angle(), 0.3 * a);
  EXPECT_GT(Eigen::AngleAxisd(R2).angle(), 0.3 * a);
}

// The remap tables send each rectified pixel to where the analytic lens model sees the same
// ray; 3D points land on the same row in both rectified images with disparity f * b / Z.
TEST(CamRectify, MapsMatchAnalyticProjectionAndEpipolarGeometry) {
  const StereoCalibration c = test_calibration(640, 480, true, true);
  Rectification r;
  std::string err;
  ASSERT_TRUE(compute_rectification(c, r, err)) << err;
  RemapTable m1, m2;
  build_rectify_map(c, r, 0, m1);
  build_rectify_map(c, r, 1, m2);
  EXPECT_GT(m1.valid_fraction(), 0.85);
  EXPECT_GT(m2.valid_fraction(), 0.85);
  int checked = 0;
  double worst = 0;
  for (double Z : {1500.0, 3000.0, 6000.0}) {
    for (int v = 60; v < 420; v += 40) {
      for (int u = 60; u < 580; u += 40) {
        // The 3D point seen at rectified pixel (u, v) of camera 1 at depth Z (rectified frame).
        const Eigen::Vector3d Yr((u - r.cx_px) / r.focal_px * Z, (v - r.cy_px) / r.focal_px * Z, Z);
        const Eigen::Vector3d X1 = M(r.R1).transpose() * Yr;
        // In rectified camera 2 it appears on the same row, shifted by the disparity f b / Z.
        const double d = r.focal_px * r.baseline / Z;
        const int u2 = static_cast<int>(std::lround(u - d));
        ASSERT_GE(u2, 0);
        double sx = 0, sy = 0;
        ASSERT_TRUE(m1.source(u, v, sx, sy));
        const Eigen::Vector2d p1 = project_raw(c, 0, X1);
        worst = std::fmax(worst, std::hypot(sx - p1.x(), sy - p1.y()));
        // Camera 2's table at (u - d, v) must point at the point's raw projection in camera 2.
        const Eigen::Vector3d Yr2 = Yr + Eigen::Vector3d(-(u - d - u2) * Z / r.focal_px, 0, 0);
        const Eigen::Vector2d p2 = project_raw(c, 1, M(r.R1).transpose() * Yr2);
        ASSERT_TRUE(m2.source(u2, v, sx, sy));
        worst = std::fmax(worst, std::hypot(sx - p2.x(), sy - p2.y()));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
  EXPECT_LT(worst, 0.01) << "worst map error, px";  // Q8 table: at most 1/512 px per axis
}

// Identity calibration: the table is the identity, the image comes back unchanged.
TEST(CamRectify, IdentityCalibrationIsExact) {
  StereoCalibration c = test_calibration(64, 48, false, false);
  c.K1 = c.K2 = {50, 0, 31.5, 0, 50, 23.5, 0, 0, 1};
  c.T = {-100, 0, 0};
  Rectification r;
  std::string err;
  ASSERT_TRUE(compute_rectification(c, r, err)) << err;
  RemapTable m;
  build_rectify_map(c, r, 0, m);
  std::vector<std::uint8_t> src(64 * 48 * 3), dst(src.size());
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<std::uint8_t>(i * 31 % 251);
  m.apply(src.data(), 64 * 3, dst.data(), 64 * 3, 3);
  EXPECT_EQ(src, dst);
}

TEST(CamRectify, RejectsBadCalibration) {
  StereoCalibration c = test_calibration(640, 480, false, false);
  Rectification r;
  std::string err;
  c.R[0] = 2;  // not a rotation
  EXPECT_FALSE(compute_rectification(c, r, err));
  EXPECT_NE(err.find("rotation"), std::string::npos);
  c = test_calibration(640, 480, false, false);
  c.T = {0, 0, 0};
  EXPECT_FALSE(compute_rectification(c, r, err));
  c = test_calibration(640, 480, false, false);
  c.width = 0;
  EXPECT_FALSE(compute_rectification(c, r, err));
}

TEST(CamRectify, CalibrationFileRoundTripAndStereoCalibSplitFiles) {
  const StereoCalibration c = test_calibration(640, 480, true, true);
  std::string err;
  const hc::test::TempDir tmp("hc_cam_test_");
  const std::string p = tmp.file("calib.yml");
  ASSERT_TRUE(write_calibration(p, c, err)) << err;
  StereoCalibration back;
  ASSERT_TRUE(read_calibration(p, back, err)) << err;
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 480);
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(back.R[i], c.R[i]);
  for (int i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(back.D2[i], c.D2[i]);

  // stereo_calib's output: intrinsics.yml (M1, D1, M2, D2 with 5 or 14 coefficients) and
  // extrinsics.yml (R, T, ...), no image size.
  const std::string pi = tmp.file("intrinsics.yml"), pe = tmp.file("extrinsics.yml");
  {
    std::ofstream f(pi);
    f << "%YAML:1.0\nM1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 520., 0., 322., 0., 518., 236., 0., 0., 1. ]\n"
         "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.2, 0.05, 0.001, -0.0008, 0. ]\n"
         "M2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 515., 0., 317., 0., 514., 243., 0., 0., 1. ]\n"
         "D2: !!opencv-matrix\n   rows: 1\n   cols: 14\n   dt: d\n   data: [ -0.18, 0.04, 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0. ]\n";
    std::ofstream g(pe);
    g << "%YAML:1.0\nR: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
         "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -120., 0., 0. ]\n";
  }
  StereoCalibration s;
  ASSERT_TRUE(read_calibration(pi + "," + pe, s, err)) << err;
  EXPECT_EQ(s.width, 0);
  EXPECT_DOUBLE_EQ(s.K2[4], 514.0);
  EXPECT_DOUBLE_EQ(s.D2[1], 0.04);
  EXPECT_DOUBLE_EQ(s.T[0], -120.0);
  // Only one of the two files: R and T are missing.
  EXPECT_FALSE(read_calibration(pi, s, err));
  EXPECT_NE(err.find("R (3x3)"), std::string::npos) << err;
}

TEST(CamRectify, MalformedOrMissingFileIsAnError) {
  StereoCalibration s;
  std::string err;
  EXPECT_FALSE(read_calibration("/nonexistent/calib.yml", s, err));
  EXPECT_NE(err.find("cannot open"), std::string::npos);
  const hc::test::TempDir tmp("hc_cam_test_");
  const std::string p = tmp.file("bad.yml");
  {
    std::ofstream f(p);
    f << "%YAML:1.0\nK1: [ this is : not { a matrix\n";
  }
  EXPECT_FALSE(read_calibration(p, s, err));
  EXPECT_FALSE(err.empty());
}

// A calibration file in stereo_calib's YAML with K1 replaced by `k1` (the text after "K1:") and
// `extra` appended.
std::string calib_yaml(const std::string& k1, const std::string& extra = "") {
  auto mat = [](const char* name, int rows, int cols, const char* data) {
    return std::string(name) + ": !!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " +
           std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]\n";
  };
  return "%YAML:1.0\nK1:" + k1 + mat("D1", 1, 5, "-0.2, 0.05, 0.001, -0.0008, 0.") +
         mat("K2", 3, 3, "515., 0., 317., 0., 514., 243., 0., 0., 1.") + mat("D2", 1, 5, "-0.18, 0.04, 0., 0., 0.") +
         mat("R", 3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.") + mat("T", 3, 1, "-120., 0., 0.") + extra;
}
const char* const kGoodK1 = " !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 520., 0., 322., 0., 518., 236., 0., 0., 1. ]\n";

bool read_text(const std::string& text, const char* name, StereoCalibration& s, std::string& err) {
  const hc::test::TempDir tmp("hc_cam_test_");
  const std::string p = tmp.file(name);
  {
    std::ofstream f(p);
    f << text;
  }
  return read_calibration(p, s, err);
}

TEST(CamRectify, CalibrationMatrixDeclaringAHugeSizeIsAnErrorNotAnAllocation) {
  StereoCalibration s;
  std::string err;
  ASSERT_TRUE(read_text(calib_yaml(kGoodK1), "good.yml", s, err)) << err;
  // OpenCV allocated rows x cols (80 GB here) before comparing it with the data given (found by
  // tests/fuzz/fuzz_calibration.cpp: out-of-memory under libFuzzer's malloc limit).
  EXPECT_FALSE(read_text(calib_yaml(" !!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n   data: [ 1. ]\n"),
                         "huge.yml", s, err));
  EXPECT_NE(err.find("K1 declares 100000x100000"), std::string::npos) << err;
  EXPECT_FALSE(read_text(calib_yaml(" !!opencv-nd-matrix\n   sizes: [ 3, 3, 100000 ]\n   dt: d\n   data: [ 1. ]\n"),
                         "nd.yml", s, err));
  EXPECT_NE(err.find("K1 is not a matrix"), std::string::npos) << err;
}

TEST(CamRectify, CalibrationWithNonFiniteNumbersIsAnError) {
  StereoCalibration s;
  std::string err;
  // A NaN focal length passed every later check (NaN <= 0 is false) and rectified to black images.
  EXPECT_FALSE(read_text(calib_yaml(" !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ .nan, 0., 322., 0., 518., 236., 0., 0., 1. ]\n"),
                         "nan.yml", s, err));
  EXPECT_NE(err.find("K1 has a number that is not finite"), std::string::npos) << err;
  std::string text = calib_yaml(kGoodK1);
  text.replace(text.find("-120."), 5, "-.Inf");
  EXPECT_FALSE(read_text(text, "inf.yml", s, err));
  EXPECT_NE(err.find("T has a number that is not finite"), std::string::npos) << err;
}

TEST(CamRectify, CalibrationImageSizeMustBeWholePixels) {
  StereoCalibration s;
  std::string err;
  ASSERT_TRUE(read_text(calib_yaml(kGoodK1, "image_size: [ 640, 480 ]\n"), "size.yml", s, err)) << err;
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 480);
  ASSERT_TRUE(read_text(calib_yaml(kGoodK1, "image_size: [ 0, 0 ]\n"), "nosize.yml", s, err)) << err;  // write_calibration's "none"
  EXPECT_EQ(s.width, 0);
  // FileNode's int conversion made a word INT_MAX and let negative sizes through.
  for (const char* bad : {"image_width: abc\nimage_height: 480\n", "image_size: [ -640, 480 ]\n", "image_size: [ 640.5, 480 ]\n",
                          "image_size: [ 70000, 480 ]\n", "image_width: 640\n"}) {
    EXPECT_FALSE(read_text(calib_yaml(kGoodK1, bad), "badsize.yml", s, err)) << bad;
    EXPECT_NE(err.find("image size"), std::string::npos) << bad << ": " << err;
  }
}

TEST(CamRectify, OversizedCalibrationFileIsRefusedUnread) {
  StereoCalibration s;
  std::string err;
  std::string text = calib_yaml(kGoodK1);
  text += std::string(2 << 20, '#') + "\n";  // a valid file padded past 1 MiB with a comment
  EXPECT_FALSE(read_text(text, "big.yml", s, err));
  EXPECT_NE(err.find("too large for a calibration file"), std::string::npos) << err;
}

TEST(CamRectify, CalibrationParseErrorIsOneLineWithFileAndLine) {
  StereoCalibration s;
  std::string err;
  const hc::test::TempDir tmp("hc_cam_test_");
  const std::string p = tmp.file("parse.yml");
  {
    std::ofstream f(p);
    f << "%YAML:1.0\nK1: [ 1, 2 3 ]\n";
  }
  EXPECT_FALSE(read_calibration(p, s, err));
  // OpenCV 4.6 puts "FILE(LINE): what" in the exception's function name; e.msg added its own
  // source path and a newline.
  EXPECT_EQ(err.rfind(p + "(2): ", 0), 0u) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
}

TEST(CamRectify, CalibrationThatBreaksOpenCvsParserIsAnErrorNotAnException) {
  StereoCalibration s;
  std::string err;
  bool ok = true;
  // OpenCV 4.6's YAML parser throws std::length_error (not a cv::Exception) for an empty key in a
  // nested map after another key; it escaped read_calibration and ended the appliance in
  // std::terminate (found by tests/fuzz/fuzz_calibration.cpp).
  EXPECT_NO_THROW(ok = read_text(calib_yaml(kGoodK1, "R2:\n   rows: 3\n   :dt d\n"), "emptykey.yml", s, err));
  EXPECT_FALSE(ok);
  EXPECT_NE(err.find("not a readable OpenCV calibration file"), std::string::npos) << err;
}

TEST(CamRectify, CalibrationThatHangsOpenCvsParserIsAnErrorNotAHang) {
  // OpenCV 4.6's YAML parser never returns on this file (found by tests/fuzz/fuzz_calibration.cpp);
  // the appliance hung at start-up on it. read_calibration must give up within its 2 s.
  hc::test::TempDir tmp("hc_cam_test_");
  const std::string p = tmp.file("hang.yml");
  {
    std::ofstream f(p);
    f << "%YAML:1.0\n s:3\n5, -\n";
  }
  auto done = std::async(std::launch::async, [p] {
    StereoCalibration s;
    std::string err;
    const bool ok = read_calibration(p, s, err);
    return std::make_pair(ok, err);
  });
  if (done.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    tmp.remove();  // _Exit runs no destructors
    std::fprintf(stderr, "FAILED: read_calibration did not return within 10 s\n");
    std::_Exit(1);  // the parse cannot be stopped, and the future would wait for it for ever
  }
  const auto [ok, err] = done.get();
  EXPECT_FALSE(ok);
  EXPECT_NE(err.find("did not finish"), std::string::npos) << err;
}

TEST(CamRectify, CalibrationThatCrashesOpenCvsParserIsAnErrorNotACrash) {
  // OpenCV 4.6's XML parser reads through a null pointer when the file ends inside an attribute
  // (found by tests/fuzz/fuzz_calibration.cpp): the appliance died at start-up on it.
  StereoCalibration s;
  std::string err;
  EXPECT_FALSE(read_text("<?xml n=\"\"?><opencv_storage><e><K d=", "segv.xml", s, err));
  EXPECT_NE(err.find("parser crashed"), std::string::npos) << err;
}

// A smooth, textured rectified scene for the image-level round trip.
std::vector<std::uint8_t> scene(int w, int h, int seed) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        img[(static_cast<std::size_t>(y) * w + x) * 3 + c] = static_cast<std::uint8_t>(
            128 + 90 * std::sin(0.11 * x + 0.7 * c + seed) * std::cos(0.09 * y - 0.3 * c));
  return img;
}

// The whole path: a rectified source (the simulator's role) -> DistortingCamera (what real
// lenses with this calibration deliver) -> RectifyingCamera -> equals the source again.
TEST(CamRectify, RectifyOfDistortedSourceReturnsTheSource) {
  const int w = 320, h = 240;
  StereoCalibration c = test_calibration(w, h, true, true);
  Rectification r;
  std::string err;
  ASSERT_TRUE(compute_rectification(c, r, err)) << err;
  hal::CameraInfo info;
  info.width = w;
  info.height = h;
  info.format = hal::PixelFormat::rgb8;
  info.focal_px = r.focal_px;  // the source is rendered with the rectified geometry
  info.cx_px = r.cx_px;
  info.cy_px = r.cy_px;
  info.baseline_mm = r.baseline;
  auto fake = std::make_unique<FakeCamera>(info);
  const auto L = scene(w, h, 0), R = scene(w, h, 2);
  fake->frames.push_back({L, R});
  auto distort = std::make_unique<DistortingCamera>(std::move(fake), c);
  RectifyingCamera cam(std::move(distort), c);
  ASSERT_EQ(cam.open(), hal::Status::ok);
  hal::CameraInfo out_info;
  ASSERT_EQ(cam.info(out_info), hal::Status::ok);
  EXPECT_DOUBLE_EQ(out_info.focal_px, r.focal_px);
  EXPECT_DOUBLE_EQ(out_info.cx_px, r.cx_px);
  EXPECT_NEAR(out_info.baseline_mm, r.baseline, 1e-9);

  std::vector<std::uint8_t> ol(L.size()), orr(R.size());
  hal::StereoFrame f;
  f.left = {ol.data(), static_cast<std::uint32_t>(ol.size()), w, h, static_cast<std::uint32_t>(w * 3), hal::PixelFormat::rgb8};
  f.right = {orr.data(), static_cast<std::uint32_t>(orr.size()), w, h, static_cast<std::uint32_t>(w * 3), hal::PixelFormat::rgb8};
  ASSERT_EQ(cam.grab(f, 100), hal::Status::ok);
  // Compare the central 80% (the borders of a distorted image have no source).
  auto err_of = [&](const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b, int& worst) {
    double sum = 0;
    int n = 0;
    worst = 0;
    for (int y = h / 10; y < h - h / 10; ++y)
      for (int x = w / 10; x < w - w / 10; ++x)
        for (int k = 0; k < 3; ++k) {
          const int d = std::abs(a[(static_cast<std::size_t>(y) * w + x) * 3 + k] - b[(static_cast<std::size_t>(y) * w + x) * 3 + k]);
          sum += d;
          worst = d > worst ? d : worst;
          ++n;
        }
    return sum / n;
  };
  int worst_l = 0, worst_r = 0;
  const double mean_l = err_of(L, ol, worst_l), mean_r = err_of(R, orr, worst_r);
  EXPECT_LT(mean_l, 1.5);
  EXPECT_LT(mean_r, 1.5);
  EXPECT_LE(worst_l, 12);  // two bilinear resamplings of a texture with |f''| ~ 1 grey level/px^2
  EXPECT_LE(worst_r, 12);

  // Without rectification the distorted image is far from the source (the test can fail).
  auto fake2 = std::make_unique<FakeCamera>(info);
  fake2->frames.push_back({L, R});
  DistortingCamera raw(std::move(fake2), c);
  ASSERT_EQ(raw.open(), hal::Status::ok);
  ASSERT_EQ(raw.grab(f, 100), hal::Status::ok);
  int worst_raw = 0;
  EXPECT_GT(err_of(L, ol, worst_raw), 10.0);
}

TEST(CamRectify, SizeMismatchIsBadFormat) {
  StereoCalibration c = test_calibration(640, 480, true, true);
  hal::CameraInfo info;
  info.width = 320;
  info.height = 240;
  RectifyingCamera cam(std::make_unique<FakeCamera>(info), c);
  EXPECT_EQ(cam.open(), hal::Status::bad_format);
}

}  // namespace
}  // namespace hc::drivers
