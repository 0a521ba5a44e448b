// tests/unit/vision_front/commands_front_test.cpp — `headcount disparity` and `headcount segment` end to end on synthetic files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>
#include <random>
#include <string>
#include <vector>

#include "commands/commands.hpp"
#include "imageio/image_io.hpp"
#include "support/temp_dir.hpp"
#include "unit/vision_front/front_util.hpp"

namespace {

namespace fs = std::filesystem;

int run(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string cmd = args[0];
  const int argc = static_cast<int>(args.size());
  return cmd == "disparity" ? hc::app::cmd_disparity(argc, argv.data()) : hc::app::cmd_segment(argc, argv.data());
}

TEST(FrontCommands, DisparityFullFrameAndMasked) {
  const hc::test::TempDir tmp("hc_front_disp_");
  const fs::path d = tmp.path();
  hc::test::Texture t(21);
  const int w = 120, h = 90;
  std::vector<std::uint8_t> l(w * h * 3), r(w * h * 3), m(w * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        l[(y * w + x) * 3 + c] = t.sample(x, y);
        r[(y * w + x) * 3 + c] = t.sample(x + 6, y);
      }
  for (int y = 30; y < 60; ++y)
    for (int x = 50; x < 90; ++x) m[y * w + x] = 255;
  std::string err;
  ASSERT_TRUE(hc::drivers::write_image8((d / "l.ppm").string(), w, h, 3, l.data(), w * 3, err)) << err;
  ASSERT_TRUE(hc::drivers::write_image8((d / "r.png").string(), w, h, 3, r.data(), w * 3, err)) << err;
  ASSERT_TRUE(hc::drivers::write_image8((d / "m.pgm").string(), w, h, 1, m.data(), w, err)) << err;
  // The right mask is all foreground (a plain 255 image).
  std::vector<std::uint8_t> all(w * h, 255);
  ASSERT_TRUE(hc::drivers::write_image8((d / "all.pgm").string(), w, h, 1, all.data(), w, err)) << err;
  ASSERT_EQ(run({"disparity", "--left", (d / "l.ppm").string(), "--right", (d / "r.png").string(), "--max-disp", "16",
                 "--out", (d / "full.pgm").string()}),
            0);
  ASSERT_EQ(run({"disparity", "--left", (d / "l.ppm").string(), "--right", (d / "r.png").string(), "--mask-left",
                 (d / "m.pgm").string(), "--mask-right", (d / "all.pgm").string(), "--max-disp", "16", "--out",
                 (d / "masked.pgm").string()}),
            0);
  hc::drivers::Image full, masked;
  ASSERT_TRUE(hc::drivers::read_image((d / "full.pgm").string(), full, err)) << err;
  ASSERT_TRUE(hc::drivers::read_image((d / "masked.pgm").string(), masked, err)) << err;
  ASSERT_EQ(full.bits, 16);
  EXPECT_NEAR(full.pixels16[45 * w + 70], 6 * 16, 2);
  EXPECT_NEAR(masked.pixels16[45 * w + 70], 6 * 16, 2);
  EXPECT_EQ(masked.pixels16[10 * w + 70], 0) << "outside the mask";
  EXPECT_NE(full.pixels16[10 * w + 70], 0);
  // Usage errors.
  EXPECT_EQ(run({"disparity", "--left", (d / "l.ppm").string()}), 2);
  EXPECT_EQ(run({"disparity", "--left", (d / "l.ppm").string(), "--right", (d / "r.png").string(), "--max-disp", "x",
                 "--out", (d / "o.pgm").string()}),
            2);
}

TEST(FrontCommands, DisparityFullFrameFillIsOnByDefaultAndOffWithMasksOrTheKey) {
  const hc::test::TempDir tmp("hc_front_fill_");
  const fs::path d = tmp.path();
  hc::test::Texture t(5);
  const int w = 96, h = 72;
  std::vector<std::uint8_t> l(w * h), r(w * h), m(w * h, 0), all(w * h, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      l[y * w + x] = t.sample(x, y);
      r[y * w + x] = t.sample(x + 5, y);
    }
  for (int y = 20; y < 50; ++y)
    for (int x = 30; x < 70; ++x) m[y * w + x] = 255;
  std::string err;
  ASSERT_TRUE(hc::drivers::write_image8((d / "l.pgm").string(), w, h, 1, l.data(), w, err)) << err;
  ASSERT_TRUE(hc::drivers::write_image8((d / "r.pgm").string(), w, h, 1, r.data(), w, err)) << err;
  ASSERT_TRUE(hc::drivers::write_image8((d / "m.pgm").string(), w, h, 1, m.data(), w, err)) << err;
  ASSERT_TRUE(hc::drivers::write_image8((d / "all.pgm").string(), w, h, 1, all.data(), w, err)) << err;
  const std::string L = (d / "l.pgm").string(), R = (d / "r.pgm").string();
  ASSERT_EQ(run({"disparity", "--left", L, "--right", R, "--max-disp", "16", "--out", (d / "on.pgm").string()}), 0);
  ASSERT_EQ(run({"disparity", "--left", L, "--right", R, "--max-disp", "16", "--out", (d / "off.pgm").string(), "--set",
                 "vision.fullframe.fill=false"}),
            0);
  ASSERT_EQ(run({"disparity", "--left", L, "--right", R, "--mask-left", (d / "m.pgm").string(), "--mask-right",
                 (d / "all.pgm").string(), "--max-disp", "16", "--out", (d / "masked.pgm").string()}),
            0);
  hc::drivers::Image on, off, masked;
  ASSERT_TRUE(hc::drivers::read_image((d / "on.pgm").string(), on, err)) << err;
  ASSERT_TRUE(hc::drivers::read_image((d / "off.pgm").string(), off, err)) << err;
  ASSERT_TRUE(hc::drivers::read_image((d / "masked.pgm").string(), masked, err)) << err;
  // The corner no 11x11 window reaches: empty from the matcher, the neighbouring surface's with the fill.
  EXPECT_EQ(off.pixels16[0], 0);
  EXPECT_NEAR(on.pixels16[0], 5 * 16, 4);
  std::size_t n_on = 0, n_off = 0;
  for (std::size_t i = 0; i < on.pixels16.size(); ++i) {
    n_on += on.pixels16[i] != 0;
    n_off += off.pixels16[i] != 0;
  }
  EXPECT_EQ(n_on, static_cast<std::size_t>(w) * h);
  EXPECT_LT(n_off, n_on);
  // Subtraction stereo (masks) is never filled: outside the mask stays empty.
  EXPECT_EQ(masked.pixels16[5 * w + 5], 0);
  EXPECT_EQ(masked.pixels16[10 * w + 50], 0);
}

TEST(FrontCommands, SegmentWritesCdnetLabelsPerFrame) {
  const hc::test::TempDir tmp_in("hc_front_seg_in_"), tmp_out("hc_front_seg_out_");
  const fs::path in = tmp_in.path(), out = tmp_out.path();
  const int w = 64, h = 48, n = 30;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(60, 200);
  std::vector<std::uint8_t> base(w * h * 3);
  for (auto& v : base) v = static_cast<std::uint8_t>(u(rng));
  std::string err;
  for (int i = 0; i < n; ++i) {
    std::vector<std::uint8_t> f = base;
    if (i >= 25)
      for (int y = 10; y < 30; ++y)
        for (int x = 10; x < 30; ++x) {
          f[(y * w + x) * 3 + 0] = 250;  // a red object
          f[(y * w + x) * 3 + 1] = 10;
          f[(y * w + x) * 3 + 2] = 10;
          const int sx = x + 25;  // and its shadow: 0.6x darker, same chroma
          for (int c = 0; c < 3; ++c) f[(y * w + sx) * 3 + c] = static_cast<std::uint8_t>(base[(y * w + sx) * 3 + c] * 6 / 10);
        }
    char name[32];
    std::snprintf(name, sizeof name, "f%03d.png", i);
    ASSERT_TRUE(hc::drivers::write_image8((in / name).string(), w, h, 3, f.data(), w * 3, err)) << err;
  }
  ASSERT_EQ(run({"segment", "--frames", in.string(), "--out", out.string(), "--set", "vision.background.learn_frames=20"}), 0);
  hc::drivers::Image lab;
  ASSERT_TRUE(hc::drivers::read_image((out / "f029.pgm").string(), lab, err)) << err;
  ASSERT_EQ(lab.width, w);
  int fg = 0, sh = 0, other = 0;
  for (int y = 10; y < 30; ++y)
    for (int x = 10; x < 30; ++x) {
      fg += lab.pixels8[y * w + x] == 255;
      sh += lab.pixels8[y * w + x + 25] == 50;
    }
  for (auto v : lab.pixels8) other += v != 0 && v != 50 && v != 255;
  EXPECT_GT(fg, 380);
  EXPECT_GT(sh, 360);
  EXPECT_EQ(other, 0);
  EXPECT_TRUE(fs::exists(out / "f000.pgm"));
  EXPECT_EQ(run({"segment", "--frames", (in / "nope").string(), "--out", out.string()}), 1);
}

}  // namespace
