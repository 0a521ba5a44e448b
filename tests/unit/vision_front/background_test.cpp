// tests/unit/vision_front/background_test.cpp — background model: learning, detection, drift, gain step, relearn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>

#include "firmware/background.hpp"
#include "firmware/shadow.hpp"
#include "unit/vision_front/front_util.hpp"

namespace {

using hc::test::Img;
using namespace hc::fw;

constexpr int kW = 96, kH = 72;

// Static textured scene + Gaussian noise (sigma 2) + offset; optional dark square at (sx, sy).
struct Scene {
  Img<std::uint8_t> base{kW, kH, 3};
  std::mt19937 rng{42};
  Scene() {
    std::uniform_int_distribution<int> u(40, 200);
    for (auto& v : base.px) v = static_cast<std::uint8_t>(u(rng));
  }
  Img<std::uint8_t> frame(int offset, int sx = -1, int sy = -1, int size = 16) {
    std::normal_distribution<double> n(0, 2.0);
    Img<std::uint8_t> f(kW, kH, 3);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c) {
          int v = base.at(x, y, c) + offset + static_cast<int>(std::lround(n(rng)));
          if (sx >= 0 && x >= sx && x < sx + size && y >= sy && y < sy + size) v = c == 0 ? 240 : 10;
          f.at(x, y, c) = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
        }
    return f;
  }
};

int count_fg(const Img<std::uint8_t>& m, int x0 = 0, int y0 = 0, int x1 = kW, int y1 = kH) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += m.at(x, y) == kLabelForeground;
  return n;
}

// Paints the box [xa, xb) x [ya, yb) of a colour frame one colour (someone flat-coloured).
void paint(Img<std::uint8_t>& f, int xa, int ya, int xb, int yb, int r, int g, int b) {
  for (int y = ya; y < yb; ++y)
    for (int x = xa; x < xb; ++x) {
      f.at(x, y, 0) = static_cast<std::uint8_t>(r);
      f.at(x, y, 1) = static_cast<std::uint8_t>(g);
      f.at(x, y, 2) = static_cast<std::uint8_t>(b);
    }
}

TEST(FrontBackground, LearnsThenDetectsAnObject) {
  Scene sc;
  BackgroundModel bm;
  BackgroundParams p;
  ASSERT_TRUE(bm.init(kW, kH, 3, p));
  Img<std::uint8_t> mask(kW, kH);
  for (int i = 0; i < p.learn_frames; ++i) {
    EXPECT_TRUE(bm.learning());
    bm.apply(sc.frame(0).cview(), mask.view());
    EXPECT_EQ(count_fg(mask), 0);
  }
  EXPECT_FALSE(bm.learning());
  for (int i = 0; i < 20; ++i) bm.apply(sc.frame(0).cview(), mask.view());
  EXPECT_LT(count_fg(mask), kW * kH / 200) << "noise-only frame: under 0.5% false foreground";
  bm.apply(sc.frame(0, 40, 30).cview(), mask.view());
  EXPECT_GT(count_fg(mask, 40, 30, 56, 46), 16 * 16 * 95 / 100);
  EXPECT_EQ(bm.foreground_px(), static_cast<std::uint32_t>(count_fg(mask)));
}

TEST(FrontBackground, LearnsWhilePeopleWalkThrough) {
  Scene sc;
  BackgroundModel bm;
  BackgroundParams p;
  ASSERT_TRUE(bm.init(kW, kH, 3, p));
  Img<std::uint8_t> mask(kW, kH);
  // An object walks across during the whole learning period (2 px a frame).
  for (int i = 0; i < p.learn_frames; ++i) bm.apply(sc.frame(0, (i * 2) % (kW - 16), 28).cview(), mask.view());
  ASSERT_FALSE(bm.learning());
  bm.apply(sc.frame(0).cview(), mask.view());
  EXPECT_LT(count_fg(mask), kW * kH / 100) << "the walker must not be learnt into the background";
  auto bad_px = [&] {
    const auto bg = bm.background();
    int bad = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) bad += std::abs(static_cast<int>(bg.at(x, y, 0)) - sc.base.at(x, y, 0)) > 8;
    return bad;
  };
  // The walker covered each pixel on its path for 8 of the 60 frames; the last of its trail is
  // still a few levels off right after learning, and gone after a second of empty scene.
  EXPECT_LT(bad_px(), kW * kH * 3 / 100);
  for (int i = 0; i < 30; ++i) bm.apply(sc.frame(0).cview(), mask.view());
  EXPECT_LT(bad_px(), kW * kH / 200);
}

// A crowd: a patch of the scene is covered on most learning frames (3 of every 5 slots of 4
// frames), each time by someone of another colour. The background is what the pixel showed most
// often, so right after learning the empty scene is background and someone new is seen in full.
// (A running median alone kept the crowd's trail; a spread learnt as a mean was at its cap there,
// so people were missed for seconds after learning: dense's gallery, 2026-12-22.)
TEST(FrontBackground, ACrowdOfManyColoursOnMostFramesIsNotLearnt) {
  Scene sc;
  BackgroundModel bm;
  BackgroundParams p;
  ASSERT_TRUE(bm.init(kW, kH, 3, p));
  Img<std::uint8_t> mask(kW, kH);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> colour(0, 255);
  constexpr int x0 = 16, y0 = 16, x1 = 80, y1 = 56;
  int r = 0, g = 0, b = 0;
  for (int i = 0; i < p.learn_frames; ++i) {
    Img<std::uint8_t> f = sc.frame(0);
    if (i % 4 == 0) r = colour(rng), g = colour(rng), b = colour(rng);
    if ((i / 4) % 5 >= 2) paint(f, x0, y0, x1, y1, r, g, b);
    bm.apply(f.cview(), mask.view());
  }
  ASSERT_FALSE(bm.learning());
  bm.apply(sc.frame(0).cview(), mask.view());
  EXPECT_LT(count_fg(mask, x0, y0, x1, y1), (x1 - x0) * (y1 - y0) / 100) << "the crowd must not be learnt";
  // Someone new right after learning, a mid grey 60 levels off the scene's mean: seen in full.
  Img<std::uint8_t> f = sc.frame(0);
  for (int y = 30; y < 46; ++y)
    for (int x = 40; x < 56; ++x)
      for (int c = 0; c < 3; ++c) f.at(x, y, c) = static_cast<std::uint8_t>(sc.base.at(x, y, c) > 120 ? 60 : 180);
  bm.apply(f.cview(), mask.view());
  EXPECT_GT(count_fg(mask, 40, 30, 56, 46), 16 * 16 * 95 / 100) << "the crowd must not inflate the spread";
}

// Where a crowd hid the floor on most learning frames (someone standing for the first 24, the
// floor for 8, then a stream of people of other colours) no candidate has a clear majority. Such
// weak pixels go on voting after learning: the floor is taken within a second of showing itself,
// where a model that only follows the floor at the foreground rate (1/1024 per frame) keeps the
// patch foreground for a minute. Someone who stands still after learning where the floor was
// learnt well stays foreground.
TEST(FrontBackground, AFloorTheCrowdHidWhileLearningIsTakenOnceItShows) {
  Scene sc;
  BackgroundModel bm;
  BackgroundParams p;
  ASSERT_TRUE(bm.init(kW, kH, 3, p));
  ASSERT_EQ(p.learn_frames, 60);
  Img<std::uint8_t> mask(kW, kH);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> colour(0, 255);
  constexpr int x0 = 8, y0 = 8, x1 = 40, y1 = 40;  // the crowd's patch
  for (int i = 0; i < p.learn_frames; ++i) {
    Img<std::uint8_t> f = sc.frame(0);
    if (i < 24) paint(f, x0, y0, x1, y1, 250, 250, 0);
    else if (i >= 32) paint(f, x0, y0, x1, y1, colour(rng), colour(rng), colour(rng));
    bm.apply(f.cview(), mask.view());
  }
  ASSERT_FALSE(bm.learning());
  const int patch = (x1 - x0) * (y1 - y0);
  for (int i = 0; i < 15; ++i) bm.apply(sc.frame(0).cview(), mask.view());
  EXPECT_LT(count_fg(mask, x0, y0, x1, y1), patch / 100) << "the floor has shown for 15 frames (1 s)";
  // A stander after learning, on floor learnt well: still foreground 150 frames (10 s at 15 fps) on.
  for (int i = 0; i < 150; ++i) {
    Img<std::uint8_t> f = sc.frame(0);
    paint(f, 56, 24, 72, 56, 240, 10, 10);
    bm.apply(f.cview(), mask.view());
  }
  EXPECT_GT(count_fg(mask, 56, 24, 72, 56), 16 * 32 * 95 / 100);
}

TEST(FrontBackground, FollowsSlowDriftAndRecoversFromGainStep) {
  Scene sc;
  BackgroundModel bm;
  BackgroundParams p;
  ASSERT_TRUE(bm.init(kW, kH, 3, p));
  Img<std::uint8_t> mask(kW, kH);
  for (int i = 0; i < p.learn_frames; ++i) bm.apply(sc.frame(0).cview(), mask.view());
  // Slow drift: +1 grey level every 8 frames, 30 levels in total.
  int worst = 0;
  for (int i = 0; i < 240; ++i) {
    bm.apply(sc.frame(i / 8).cview(), mask.view());
    worst = std::max(worst, count_fg(mask));
  }
  EXPECT_LT(worst, kW * kH / 100) << "slow drift must stay background";
  // Sudden gain step of +45 levels: detected as a global change, relearnt within a few seconds.
  const std::uint32_t before = bm.global_changes();
  int recovered_at = -1;
  for (int i = 0; i < 150; ++i) {
    bm.apply(sc.frame(30 + 45).cview(), mask.view());
    if (i < p.global_change_frames) {
      EXPECT_EQ(count_fg(mask), 0) << "frame " << i << " of an unexplained global change: mask cleared";
    }
    if (recovered_at < 0 && !bm.learning() && i > 3 && count_fg(mask) < kW * kH / 100) recovered_at = i;
  }
  EXPECT_EQ(bm.global_changes(), before + 1);
  ASSERT_GE(recovered_at, 0);
  EXPECT_LE(recovered_at, 90) << "frames to recover (3 s at 30 fps)";
  // And it still sees objects afterwards.
  bm.apply(sc.frame(75, 10, 10).cview(), mask.view());
  EXPECT_GT(count_fg(mask, 10, 10, 26, 26), 16 * 16 * 9 / 10);
}

TEST(FrontBackground, CameraGainStepIsFollowedWithinFramesWithoutRelearning) {
  Scene sc;
  BackgroundModel bm;
  BackgroundParams p;
  ASSERT_TRUE(bm.init(kW, kH, 3, p));
  Img<std::uint8_t> mask(kW, kH);
  for (int i = 0; i < p.learn_frames; ++i) bm.apply(sc.frame(0).cview(), mask.view());
  ASSERT_FALSE(bm.learning());
  // Exposure x1.5 (per channel x1.5, x1.4, x1.6), a person-sized object present throughout.
  const int gain_q4[3] = {24, 22, 26};
  auto gained = [&](int sx, int sy) {
    Img<std::uint8_t> f = sc.frame(0, sx, sy);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c) f.at(x, y, c) = static_cast<std::uint8_t>(std::min(255, f.at(x, y, c) * gain_q4[c] / 16));
    return f;
  };
  int frames_to_recover = -1;
  for (int i = 0; i < 10; ++i) {
    bm.apply(gained(10, 10).cview(), mask.view());
    EXPECT_FALSE(bm.learning()) << "frame " << i << ": a gain step must not blind the counter for a relearn";
    if (frames_to_recover < 0 && count_fg(mask) - count_fg(mask, 10, 10, 26, 26) < kW * kH / 50) frames_to_recover = i;
  }
  EXPECT_EQ(bm.gain_rescales(), 1u);
  EXPECT_EQ(bm.global_changes(), 1u);
  ASSERT_GE(frames_to_recover, 0);
  EXPECT_EQ(frames_to_recover, 0) << "the frame of the step itself is classified with the scaled model";
  EXPECT_GT(count_fg(mask, 10, 10, 26, 26), 16 * 16 * 9 / 10) << "the object is still foreground";
}

TEST(FrontBackground, RelearnAndGrey) {
  Scene sc;
  BackgroundModel bm;
  BackgroundParams p;
  p.learn_frames = 10;
  ASSERT_TRUE(bm.init(kW, kH, 1, p));
  Img<std::uint8_t> grey(kW, kH), mask(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) grey.at(x, y) = sc.base.at(x, y, 1);
  for (int i = 0; i < 10; ++i) bm.apply(grey.cview(), mask.view());
  ASSERT_FALSE(bm.learning());
  for (int y = 20; y < 40; ++y)
    for (int x = 20; x < 40; ++x) grey.at(x, y) = 255;
  bm.apply(grey.cview(), mask.view());
  EXPECT_EQ(count_fg(mask, 20, 20, 40, 40), 400);
  bm.relearn();
  EXPECT_TRUE(bm.learning());
  for (int i = 0; i < 80; ++i) bm.apply(grey.cview(), mask.view());
  EXPECT_FALSE(bm.learning());
  bm.apply(grey.cview(), mask.view());
  EXPECT_EQ(count_fg(mask, 20, 20, 40, 40), 0) << "relearnt: the square is background now";
}

TEST(FrontBackground, RejectsBadInit) {
  BackgroundModel bm;
  BackgroundParams p;
  EXPECT_FALSE(bm.init(0, 10, 3, p));
  EXPECT_FALSE(bm.init(10, 10, 2, p));
  EXPECT_FALSE(bm.init(100000, 10, 3, p));
  p.rate_shift_fg = 2;  // slower than the background rate: refused
  EXPECT_FALSE(bm.init(10, 10, 3, p));
}

}  // namespace
