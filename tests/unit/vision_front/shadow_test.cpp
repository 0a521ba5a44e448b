// tests/unit/vision_front/shadow_test.cpp — Eq. (1) shadow test on synthetic shadows and objects.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "firmware/shadow.hpp"
#include "unit/vision_front/front_util.hpp"

namespace {

using hc::test::Img;
using namespace hc::fw;

constexpr int kW = 80, kH = 60;

struct Case {
  Img<std::uint8_t> bg{kW, kH, 3}, frame{kW, kH, 3}, labels{kW, kH};
};

// Background: textured colour. Left half region (x 10..34): a cast shadow, 0.6 x darker with a
// slight blue shift. Right region (x 45..69): an object of a different colour.
Case make_case() {
  Case k;
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> u(60, 200);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int g = u(rng);
      k.bg.at(x, y, 0) = static_cast<std::uint8_t>(g);
      k.bg.at(x, y, 1) = static_cast<std::uint8_t>(g * 9 / 10);
      k.bg.at(x, y, 2) = static_cast<std::uint8_t>(g * 8 / 10);
    }
  k.frame = k.bg;
  std::uniform_int_distribution<int> obj(30, 120);
  for (int y = 15; y < 45; ++y) {
    for (int x = 10; x < 35; ++x) {
      k.frame.at(x, y, 0) = static_cast<std::uint8_t>(k.bg.at(x, y, 0) * 58 / 100);
      k.frame.at(x, y, 1) = static_cast<std::uint8_t>(k.bg.at(x, y, 1) * 60 / 100);
      k.frame.at(x, y, 2) = static_cast<std::uint8_t>(k.bg.at(x, y, 2) * 63 / 100);
      k.labels.at(x, y) = kLabelForeground;
    }
    for (int x = 45; x < 70; ++x) {
      // Darker than the background but a different colour (greenish, own texture).
      const int v = obj(rng);
      k.frame.at(x, y, 0) = static_cast<std::uint8_t>(v / 3);
      k.frame.at(x, y, 1) = static_cast<std::uint8_t>(v);
      k.frame.at(x, y, 2) = static_cast<std::uint8_t>(v / 2);
      k.labels.at(x, y) = kLabelForeground;
    }
  }
  return k;
}

int count(const Img<std::uint8_t>& l, std::uint8_t v, int x0, int x1) {
  int n = 0;
  for (int y = 15; y < 45; ++y)
    for (int x = x0; x < x1; ++x) n += l.at(x, y) == v;
  return n;
}

TEST(FrontShadow, DarkerSameChromaIsShadowOtherColourIsForeground) {
  Case k = make_case();
  ShadowDetector sd;
  ASSERT_TRUE(sd.init(kW, kH, 3, ShadowParams{}));
  sd.apply(k.frame.cview(), k.bg.cview(), k.labels.view());
  const int n = 30 * 25;
  EXPECT_GT(count(k.labels, kLabelShadow, 10, 35), n * 95 / 100) << "cast shadow";
  EXPECT_GT(count(k.labels, kLabelForeground, 45, 70), n * 95 / 100) << "different colour object";
  // Background pixels are never touched.
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if ((y < 15 || y >= 45) || x < 10 || (x >= 35 && x < 45) || x >= 70) {
        ASSERT_EQ(k.labels.at(x, y), kLabelBackground);
      }
}

TEST(FrontShadow, TooDarkOrBrighterIsNotShadow) {
  Case k = make_case();
  for (int y = 15; y < 45; ++y)
    for (int x = 10; x < 35; ++x)
      for (int c = 0; c < 3; ++c) k.frame.at(x, y, c) = static_cast<std::uint8_t>(k.bg.at(x, y, c) / 4);  // 4x darker > gamma 2
  ShadowDetector sd;
  ASSERT_TRUE(sd.init(kW, kH, 3, ShadowParams{}));
  Img<std::uint8_t> lab = k.labels;
  sd.apply(k.frame.cview(), k.bg.cview(), lab.view());
  EXPECT_EQ(count(lab, kLabelShadow, 10, 35), 0);
  for (int y = 15; y < 45; ++y)
    for (int x = 10; x < 35; ++x)
      for (int c = 0; c < 3; ++c) k.frame.at(x, y, c) = static_cast<std::uint8_t>(std::min(255, k.bg.at(x, y, c) + 30));
  lab = k.labels;
  sd.apply(k.frame.cview(), k.bg.cview(), lab.view());
  EXPECT_EQ(count(lab, kLabelShadow, 10, 35), 0);
}

TEST(FrontShadow, DisabledLeavesLabelsAndGreyWorks) {
  Case k = make_case();
  ShadowParams p;
  p.enabled = false;
  ShadowDetector sd;
  ASSERT_TRUE(sd.init(kW, kH, 3, p));
  Img<std::uint8_t> lab = k.labels;
  sd.apply(k.frame.cview(), k.bg.cview(), lab.view());
  EXPECT_EQ(lab.px, k.labels.px);
  // Grey: only Psi; the even shadow is found, the textured object is not taken as shadow.
  Img<std::uint8_t> gb(kW, kH), gf(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      gb.at(x, y) = k.bg.at(x, y, 0);
      gf.at(x, y) = k.frame.at(x, y, 1);
    }
  // Without chromaticity only the cone and Psi speak: a dark textured object 2-3x darker than the
  // background passes a gamma-3 cone, so the grey case needs the tighter cone (see docs/vision.md).
  ShadowDetector sg;
  ShadowParams gp;
  gp.gamma_q8 = 512;
  ASSERT_TRUE(sg.init(kW, kH, 1, gp));
  lab = k.labels;
  sg.apply(gf.cview(), gb.cview(), lab.view());
  EXPECT_GT(count(lab, kLabelShadow, 10, 35), 30 * 25 * 9 / 10);
  EXPECT_LT(count(lab, kLabelShadow, 45, 70), 30 * 25 / 5);
}

TEST(FrontShadow, RejectsBadParams) {
  ShadowDetector sd;
  ShadowParams p;
  p.alpha_q8 = 200;
  p.beta_q8 = 200;  // alpha + beta > 1
  EXPECT_FALSE(sd.init(10, 10, 3, p));
  p = ShadowParams{};
  p.gamma_q8 = 128;  // gamma < 1 makes no cone
  EXPECT_FALSE(sd.init(10, 10, 3, p));
}

}  // namespace
