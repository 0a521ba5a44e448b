// tests/unit/tracking/refine_test.cpp — region disparity refinement recovers fractional shifts the matcher rounds.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware/refine.hpp"

namespace hc::fw {
namespace {

constexpr int kW = 120, kH = 60;

// A smooth random-ish texture sampled at real x, so that a right image shifted by a fractional
// disparity can be rendered exactly.
double texture(double x, double y) {
  return 128 + 50 * std::sin(0.71 * x + 0.3 * y) + 30 * std::sin(0.23 * x - 0.5 * y + 1.0) + 20 * std::cos(1.3 * x + 0.11 * y);
}

struct Pair {
  std::vector<std::uint8_t> left, right;
  std::vector<std::uint16_t> disp;
  ImageView<const std::uint8_t> l() const { return {left.data(), kW, kH, kW, 1}; }
  ImageView<const std::uint8_t> r() const { return {right.data(), kW, kH, kW, 1}; }
  ImageView<const std::uint16_t> d() const { return {disp.data(), kW, kH, kW, 1}; }
};

// Left = texture; right(x) = left(x + d) inside the region box, a flat grey elsewhere; the
// matcher's disparity image holds the pixel-locked value `locked_q4` inside the box.
Pair make_pair(double d_px, int locked_q4, bool flat = false) {
  Pair p;
  p.left.resize(kW * kH);
  p.right.resize(kW * kH);
  p.disp.assign(kW * kH, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      p.left[y * kW + x] = static_cast<std::uint8_t>(std::lround(flat ? 100 : texture(x, y)));
      p.right[y * kW + x] = static_cast<std::uint8_t>(std::lround(flat ? 100 : texture(x + d_px, y)));
      if (x >= 40 && x < 80 && y >= 10 && y < 50) p.disp[y * kW + x] = static_cast<std::uint16_t>(locked_q4);
    }
  return p;
}

Region box_region(int locked_q4) {
  Region r;
  r.min_u = 40;
  r.max_u = 79;
  r.min_v = 10;
  r.max_v = 49;
  r.n_px = 40 * 40;
  r.disparity_q8 = locked_q4 * 16;
  return r;
}

TEST(Refine, RecoversFractionalDisparityThePerPixelFitRounded) {
  for (const double d : {2.70, 3.15, 3.40, 5.55, 12.6}) {
    const int locked_q4 = static_cast<int>(std::lround(d)) * 16;  // what a pixel-locked matcher reports
    const Pair p = make_pair(d, locked_q4);
    const std::int32_t got_q8 = refine_disparity_q8(p.l(), p.r(), p.d(), box_region(locked_q4), RefineParams{});
    EXPECT_NEAR(got_q8 / 256.0, d, 0.03) << "true " << d;
    EXPECT_GT(std::fabs(locked_q4 / 16.0 - d), 0.1) << "the test needs a start the refinement must improve";
  }
}

TEST(Refine, KeepsTheMeanWithoutTextureOrPixels) {
  const Pair flat = make_pair(3.3, 48, true);
  EXPECT_EQ(refine_disparity_q8(flat.l(), flat.r(), flat.d(), box_region(48), RefineParams{}), 48 * 16);
  Pair empty = make_pair(3.3, 48);
  empty.disp.assign(kW * kH, 0);  // no pixel of the box has a disparity near the region's
  EXPECT_EQ(refine_disparity_q8(empty.l(), empty.r(), empty.d(), box_region(48), RefineParams{}), 48 * 16);
}

TEST(Refine, IgnoresOutlierPixels) {
  Pair p = make_pair(3.3, 48);
  // An occluding object in the right image over a quarter of the box: large residuals, left out.
  for (int y = 10; y < 30; ++y)
    for (int x = 36; x < 56; ++x) p.right[y * kW + x] = static_cast<std::uint8_t>((x * 37 + y * 91) % 256);
  const std::int32_t got_q8 = refine_disparity_q8(p.l(), p.r(), p.d(), box_region(48), RefineParams{});
  EXPECT_NEAR(got_q8 / 256.0, 3.3, 0.08);
}

}  // namespace
}  // namespace hc::fw
