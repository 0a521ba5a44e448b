// tests/unit/camera/commands_test.cpp — `headcount decode` and `headcount record` end to end, into the replay format.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "commands/commands.hpp"
#include "decode/decode.hpp"
#include "fake/fake_backends.hpp"
#include "imageio/image_io.hpp"
#include "pattern/pattern_camera.hpp"
#include "support/temp_dir.hpp"

namespace hc::app {
namespace {

using Bytes = std::vector<std::uint8_t>;

int run(const char* name, int (*fn)(int, char**), std::vector<std::string> a) {
  a.insert(a.begin(), name);
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  return fn(static_cast<int>(a.size()), argv.data());
}

void rm_rf(const std::string& d) { (void)std::system(("rm -rf '" + d + "'").c_str()); }

bool read_png(const std::string& path, drivers::Image& img) {
  std::string err;
  const bool ok = drivers::read_image(path, img, err);
  EXPECT_TRUE(ok) << err;
  return ok;
}

bool exists(const std::string& p) { return access(p.c_str(), F_OK) == 0; }

// Synthesised stereo-interleaved Bayer frames -> decode -> replay PNGs equal to the demosaic of
// the same mosaics (the dc1394 driver's path), and the left/right byte order kept.
TEST(CamCommands, DecodeBb2InterleavedBayerToReplay) {
  const int w = 64, h = 48, frames = 3;
  const hc::test::TempDir tmp("hc_cam_cmd_bb2_");
  const std::string in = tmp.file("bb2.raw"), out = tmp.file("bb2");
  std::vector<Bytes> L, R;
  {
    std::ofstream f(in, std::ios::binary);
    for (int k = 0; k < frames; ++k) {
      Bytes rgb_l(w * h * 3), rgb_r(w * h * 3), ml(w * h), mr(w * h), raw(w * h * 2);
      for (int i = 0; i < w * h * 3; ++i) {
        rgb_l[i] = static_cast<std::uint8_t>(40 + (i * 7 + k * 13) % 150);
        rgb_r[i] = static_cast<std::uint8_t>(200 - (i * 3 + k * 5) % 150);
      }
      drivers::decode::mosaic(rgb_l.data(), w * 3, w, h, drivers::decode::Bayer::grbg, ml.data(), w);
      drivers::decode::mosaic(rgb_r.data(), w * 3, w, h, drivers::decode::Bayer::grbg, mr.data(), w);
      drivers::decode::interleave_bb2(ml.data(), w, mr.data(), w, w, h, raw.data(), w * 2);
      f.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
      Bytes dl(w * h * 3), dr(w * h * 3);
      drivers::decode::demosaic_bilinear(ml.data(), w, w, h, drivers::decode::Bayer::grbg, dl.data(), w * 3);
      drivers::decode::demosaic_bilinear(mr.data(), w, w, h, drivers::decode::Bayer::grbg, dr.data(), w * 3);
      L.push_back(dl);
      R.push_back(dr);
    }
    f.write("xyz", 3);  // a truncated last frame: reported and ignored
  }
  ASSERT_EQ(run("decode", cmd_decode,
                {"--format", "bb2-interleaved16", "--width", "64", "--height", "48", "--in", in, "--out", out, "--bayer",
                 "GRBG"}),
            0);
  EXPECT_TRUE(exists(out + "/calib.ini"));
  EXPECT_FALSE(exists(out + "/left/000003.png"));
  for (int k = 0; k < frames; ++k) {
    drivers::Image a, b;
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.png", k);
    ASSERT_TRUE(read_png(out + "/left" + name, a));
    ASSERT_TRUE(read_png(out + "/right" + name, b));
    ASSERT_EQ(a.channels, 3);
    EXPECT_EQ(a.pixels8, L[static_cast<std::size_t>(k)]) << "left frame " << k;
    EXPECT_EQ(b.pixels8, R[static_cast<std::size_t>(k)]) << "right frame " << k;
  }
  // --raw keeps the mosaic and states the pattern for the replay driver.
  rm_rf(out);
  ASSERT_EQ(run("decode", cmd_decode,
                {"--format", "bb2-interleaved16", "--width", "64", "--height", "48", "--in", in, "--out", out, "--bayer",
                 "GRBG", "--raw"}),
            0);
  std::ifstream ci(out + "/calib.ini");
  std::string text((std::istreambuf_iterator<char>(ci)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("bayer = GRBG"), std::string::npos) << text;
  drivers::Image g;
  ASSERT_TRUE(read_png(out + "/left/000000.png", g));
  EXPECT_EQ(g.channels, 1);
}

TEST(CamCommands, DecodeSideBySideGrey) {
  const int w = 20, h = 10;
  const hc::test::TempDir tmp("hc_cam_cmd_sbs_");
  const std::string in = tmp.file("sbs.raw"), out = tmp.file("sbs");
  Bytes frame(2 * w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < 2 * w; ++x) frame[static_cast<std::size_t>(y) * 2 * w + x] = static_cast<std::uint8_t>(x < w ? x + y : 200 - x - y);
  {
    std::ofstream f(in, std::ios::binary);
    f.write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(frame.size()));
  }
  ASSERT_EQ(run("decode", cmd_decode, {"--format", "sbs-grey", "--width", "20", "--height", "10", "--in", in, "--out", out}), 0);
  drivers::Image a, b;
  ASSERT_TRUE(read_png(out + "/left/000000.png", a));
  ASSERT_TRUE(read_png(out + "/right/000000.png", b));
  ASSERT_EQ(a.width, w);
  EXPECT_EQ(a.pixels8[static_cast<std::size_t>(3) * w + 5], 8);        // x + y
  EXPECT_EQ(b.pixels8[static_cast<std::size_t>(3) * w + 5], 200 - 25 - 3);  // 200 - (w + x) - y
}

TEST(CamCommands, DecodeUsageErrors) {
  const hc::test::TempDir tmp("hc_cam_cmd_none_");
  EXPECT_EQ(run("decode", cmd_decode, {"--format", "mjpeg", "--width", "2", "--height", "2", "--in", "x", "--out", "y"}), 2);
  EXPECT_EQ(run("decode", cmd_decode, {"--format", "sbs-yuyv", "--width", "3", "--height", "2", "--in", "x", "--out", "y"}), 2);
  EXPECT_EQ(run("decode", cmd_decode, {"--format", "sbs-grey", "--width", "4", "--height", "2", "--in", "x"}), 2);
  EXPECT_EQ(run("decode", cmd_decode,
                {"--format", "sbs-grey", "--width", "4", "--height", "2", "--in", "x", "--out", "y", "--bayer", "RGGB"}), 2);
  EXPECT_EQ(run("decode", cmd_decode,
                {"--format", "sbs-grey", "--width", "4", "--height", "2", "--in", "/nonexistent/raw", "--out", tmp.file("none")}), 1);
}

// record from the pattern camera: the PNGs are exactly the frames the driver produced.
TEST(CamCommands, RecordWritesTheCameraFramesAsReplay) {
  const hc::test::TempDir tmp("hc_cam_cmd_rec_");
  const std::string out = tmp.file("rec");
  ASSERT_EQ(run("record", cmd_record,
                {"--board", std::string(HC_SOURCE_DIR) + "/board/host-sim", "--out", out, "--frames", "4", "--set",
                 "camera.driver=pattern", "--set", "camera.width=96", "--set", "camera.height=64", "--set", "camera.fps=0",
                 "--set", "camera.format=gray8"}),
            0);
  EXPECT_TRUE(exists(out + "/calib.ini"));
  EXPECT_TRUE(exists(out + "/site.conf"));
  EXPECT_TRUE(exists(out + "/left/000003.png"));
  EXPECT_FALSE(exists(out + "/left/000004.png"));
  hal::CameraInfo info;
  info.width = 96;
  info.height = 64;
  info.format = hal::PixelFormat::gray8;
  drivers::FakeClock clock;
  drivers::PatternCamera pc(info, clock);
  ASSERT_EQ(pc.open(), hal::Status::ok);
  Bytes l(96 * 64), r(96 * 64);
  hal::StereoFrame f;
  f.left = {l.data(), static_cast<std::uint32_t>(l.size()), 96, 64, 96, hal::PixelFormat::gray8};
  f.right = {r.data(), static_cast<std::uint32_t>(r.size()), 96, 64, 96, hal::PixelFormat::gray8};
  for (int k = 0; k < 4; ++k) {
    ASSERT_EQ(pc.grab(f, 100), hal::Status::ok);
    drivers::Image a, b;
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.png", k);
    ASSERT_TRUE(read_png(out + "/left" + name, a));
    ASSERT_TRUE(read_png(out + "/right" + name, b));
    EXPECT_EQ(a.pixels8, l) << k;
    EXPECT_EQ(b.pixels8, r) << k;
  }
  rm_rf(out);
  // No camera behind the rpi4-bb2 board here: a clear failure, exit 1.
  EXPECT_EQ(run("record", cmd_record, {"--board", std::string(HC_SOURCE_DIR) + "/board/rpi4-bb2", "--out", out, "--frames", "1"}), 1);
  EXPECT_EQ(run("record", cmd_record, {"--board", std::string(HC_SOURCE_DIR) + "/board/host-sim", "--out", out}), 2);
}

}  // namespace
}  // namespace hc::app
