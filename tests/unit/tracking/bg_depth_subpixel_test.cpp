// tests/unit/tracking/bg_depth_subpixel_test.cpp — SAD sub-pixel fit and the background depth test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "firmware/bg_depth.hpp"
#include "firmware/subpixel.hpp"

namespace hc::fw {
namespace {

constexpr int kW = 96, kH = 40;

double texture(double x, double y) {
  return 128 + 50 * std::sin(0.71 * x + 0.3 * y) + 30 * std::sin(0.23 * x - 0.5 * y + 1.0) + 20 * std::cos(1.3 * x + 0.11 * y);
}

TEST(Subpixel, SadFitRecoversTheFractionACensusWinnerRounds) {
  for (const double d : {3.3, 3.7, 6.45}) {
    std::vector<std::uint8_t> l(kW * kH), r(kW * kH);
    std::vector<std::uint16_t> disp(kW * kH, 0);
    const int winner_q4 = static_cast<int>(std::lround(d)) * 16;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        l[y * kW + x] = static_cast<std::uint8_t>(std::lround(texture(x, y)));
        r[y * kW + x] = static_cast<std::uint8_t>(std::lround(texture(x + d, y)));
        if (x >= 20 && x < 80 && y >= 5 && y < 35) disp[y * kW + x] = static_cast<std::uint16_t>(winner_q4);
      }
    refine_subpixel({l.data(), kW, kH, kW, 1}, {r.data(), kW, kH, kW, 1}, {disp.data(), kW, kH, kW, 1}, SubpixelParams{});
    double sum_err = 0;
    int n = 0, near = 0;
    for (int y = 5; y < 35; ++y)
      for (int x = 20; x < 80; ++x) {
        const double got = disp[y * kW + x] / 16.0;
        sum_err += got - d;
        near += std::fabs(got - d) <= 0.125;
        ++n;
      }
    EXPECT_LT(std::fabs(sum_err / n), 0.06) << "mean bias at d = " << d;
    EXPECT_GT(near, n * 8 / 10) << "share within 1/8 px at d = " << d;
    EXPECT_GT(std::fabs(winner_q4 / 16.0 - d), 0.25) << "the start must be off";
  }
}

TEST(Subpixel, WithANearImageOnlyPixelsCloseToItAreRefined) {
  std::vector<std::uint8_t> l(kW * kH), r(kW * kH);
  std::vector<std::uint16_t> disp(kW * kH, 0), near(kW * kH, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      l[y * kW + x] = static_cast<std::uint8_t>(std::lround(texture(x, y)));
      r[y * kW + x] = static_cast<std::uint8_t>(std::lround(texture(x + 3.3, y)));
      if (x >= 20 && x < 80 && y >= 5 && y < 35) disp[y * kW + x] = 48;
      near[y * kW + x] = x < 50 ? 50 : 90;  // within 1 px of 3.0 on the left half only
    }
  refine_subpixel({l.data(), kW, kH, kW, 1}, {r.data(), kW, kH, kW, 1}, {disp.data(), kW, kH, kW, 1}, SubpixelParams{},
                  {near.data(), kW, kH, kW, 1}, 16);
  int changed_left = 0, changed_right = 0;
  for (int y = 5; y < 35; ++y)
    for (int x = 20; x < 80; ++x) (x < 50 ? changed_left : changed_right) += disp[y * kW + x] != 48;
  EXPECT_GT(changed_left, 30 * 30 * 8 / 10);
  EXPECT_EQ(changed_right, 0);
}

TEST(Subpixel, DisabledLeavesTheImageAlone) {
  std::vector<std::uint8_t> l(kW * kH, 7), r(kW * kH, 9);
  std::vector<std::uint16_t> disp(kW * kH, 48);
  SubpixelParams p;
  p.enabled = false;
  refine_subpixel({l.data(), kW, kH, kW, 1}, {r.data(), kW, kH, kW, 1}, {disp.data(), kW, kH, kW, 1}, p);
  for (auto v : disp) ASSERT_EQ(v, 48);
}

TEST(BgDepth, DropsWhatLiesOnOrBehindTheBackgroundKeepsWhatStandsInFront) {
  // Background: a floor at 3.0 px; unknown (0) in the right third.
  std::vector<std::uint16_t> bg(kW * kH, 48), d(kW * kH, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 64; x < kW; ++x) bg[y * kW + x] = 0;
  d[5 * kW + 10] = 48;   // a shadow on the floor: same disparity
  d[5 * kW + 11] = 49;   // within the 1/16 px margin
  d[5 * kW + 12] = 56;   // a person 0.5 px in front
  d[5 * kW + 13] = 30;   // "behind the floor": a mismatch
  d[5 * kW + 70] = 40;   // no background disparity there: kept
  BgDepthParams p;
  p.margin_q4 = 1;  // a constant 1/16 px margin, no relative one
  p.margin_pct = 0;
  EXPECT_EQ(drop_background_depth({d.data(), kW, kH, kW, 1}, {bg.data(), kW, kH, kW, 1}, p), 3u);
  EXPECT_EQ(d[5 * kW + 10], 0);
  EXPECT_EQ(d[5 * kW + 11], 0);
  EXPECT_EQ(d[5 * kW + 12], 56);
  EXPECT_EQ(d[5 * kW + 13], 0);
  EXPECT_EQ(d[5 * kW + 70], 40);
  // The same with the per-pixel record: the mismatch 18/16 px behind the floor is "behind" (more
  // than 8/16), the shadow on it is "on the surface", the rest (kept, or no disparity) "kept".
  d[5 * kW + 10] = 48, d[5 * kW + 11] = 49, d[5 * kW + 13] = 30;
  std::vector<std::uint8_t> mark(kW * kH, 9);
  EXPECT_EQ(drop_background_depth({d.data(), kW, kH, kW, 1}, {bg.data(), kW, kH, kW, 1}, p, {mark.data(), kW, kH, kW, 1}, 8),
            3u);
  EXPECT_EQ(mark[5 * kW + 10], kDepthOnSurface);
  EXPECT_EQ(mark[5 * kW + 11], kDepthOnSurface);
  EXPECT_EQ(mark[5 * kW + 12], kDepthKept);
  EXPECT_EQ(mark[5 * kW + 13], kDepthBehind);
  EXPECT_EQ(mark[5 * kW + 70], kDepthKept);
  EXPECT_EQ(std::count(mark.begin(), mark.end(), kDepthKept), kW * kH - 3) << "every other pixel written as kept";
  // A range limit: backgrounds farther than it (disparity below min_background_q4) are not judged.
  d[5 * kW + 10] = 48;
  BgDepthParams near_only = p;
  near_only.min_background_q4 = 64;  // the floor at 3 px is beyond the range
  EXPECT_EQ(drop_background_depth({d.data(), kW, kH, kW, 1}, {bg.data(), kW, kH, kW, 1}, near_only), 0u);
  EXPECT_EQ(d[5 * kW + 10], 48);
  // The relative margin: 20 % of 3 px = 0.6 px drops the person too.
  d[5 * kW + 12] = 56;
  p.margin_pct = 20;
  drop_background_depth({d.data(), kW, kH, kW, 1}, {bg.data(), kW, kH, kW, 1}, p);
  EXPECT_EQ(d[5 * kW + 12], 0);
}

// The default margin is 2 % of the background's disparity (none below 50/16 px): a far person only
// a little in front of the far floor keeps their pixels; near the camera a shadow's disparity noise
// of a few 1/16 px is still dropped.
TEST(BgDepth, DefaultMarginGrowsWithTheBackgroundsDisparity) {
  std::vector<std::uint16_t> bg(kW * kH, 40), d(kW * kH, 0);  // far floor at 2.5 px on the left
  for (int y = 0; y < kH; ++y)
    for (int x = 64; x < kW; ++x) bg[y * kW + x] = 160;  // near floor at 10 px on the right
  d[3 * kW + 10] = 41;  // 1/16 px in front of the far floor: kept
  d[3 * kW + 11] = 40;  // on it: dropped
  d[3 * kW + 70] = 163; // 3/16 px in front of the near floor, within 2 % of 10 px: dropped
  d[3 * kW + 71] = 164; // 4/16 px in front: kept
  const BgDepthParams p;
  EXPECT_EQ(p.margin_q4, 0);
  EXPECT_EQ(p.margin_pct, 2);
  EXPECT_EQ(drop_background_depth({d.data(), kW, kH, kW, 1}, {bg.data(), kW, kH, kW, 1}, p), 2u);
  EXPECT_EQ(d[3 * kW + 10], 41);
  EXPECT_EQ(d[3 * kW + 11], 0);
  EXPECT_EQ(d[3 * kW + 70], 0);
  EXPECT_EQ(d[3 * kW + 71], 164);
}

// The row kernel against the rule written plainly, on random images and parameters.
TEST(BgDepth, RowKernelMatchesThePlainRule) {
  std::uint32_t seed = 12345;
  const auto rnd = [&]() { return seed = seed * 1664525u + 1013904223u, seed >> 8; };
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint16_t> bg(kW * kH), d(kW * kH), want;
    for (auto& v : bg) v = static_cast<std::uint16_t>(rnd() % 5 == 0 ? 0 : rnd() % (trial < 100 ? 400 : 65536));
    for (auto& v : d) v = static_cast<std::uint16_t>(rnd() % 3 == 0 ? 0 : rnd() % (trial < 100 ? 400 : 65536));
    BgDepthParams p;
    p.margin_q4 = static_cast<int>(rnd() % 8);
    p.margin_pct = static_cast<int>(rnd() % 101);
    p.min_background_q4 = rnd() % 2 ? 0 : static_cast<int>(rnd() % 100);
    const std::int32_t behind_q4 = static_cast<std::int32_t>(rnd() % 12);
    want = d;
    std::vector<std::uint8_t> want_mark(d.size(), kDepthKept), mark(d.size(), 77);  // 77: every pixel must be written
    std::uint32_t want_dropped = 0;
    for (std::size_t i = 0; i < want.size(); ++i) {
      if (want[i] == 0 || bg[i] == 0 || bg[i] < p.min_background_q4) continue;
      const std::int64_t margin = std::max<std::int64_t>(p.margin_q4, std::int64_t{bg[i]} * p.margin_pct / 100);
      if (want[i] <= bg[i] + margin) {
        want_mark[i] = want[i] + behind_q4 < bg[i] ? kDepthBehind : kDepthOnSurface;
        want[i] = 0;
        ++want_dropped;
      }
    }
    std::vector<std::uint16_t> d2 = d;
    ASSERT_EQ(drop_background_depth({d.data(), kW, kH, kW, 1}, {bg.data(), kW, kH, kW, 1}, p), want_dropped) << trial;
    ASSERT_EQ(d, want) << trial;
    ASSERT_EQ(drop_background_depth({d2.data(), kW, kH, kW, 1}, {bg.data(), kW, kH, kW, 1}, p, {mark.data(), kW, kH, kW, 1},
                                    behind_q4),
              want_dropped)
        << trial;
    ASSERT_EQ(d2, want) << trial << ": the record does not change what is dropped";
    ASSERT_EQ(mark, want_mark) << trial;
  }
}

}  // namespace
}  // namespace hc::fw
