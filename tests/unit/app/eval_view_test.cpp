// tests/unit/app/eval_view_test.cpp — eval's "wholly in view": clear of the border and of the strip the right camera cannot see.
#include <gtest/gtest.h>

#include "commands/eval_view.hpp"

namespace {

using hc::app::wholly_in_stereo_view;
// The shipped 640x480 geometry: b = 120 mm, f = 513.5 px, census radius 5. At z = 4400 mm, d = 14.0 px:
// the right camera sees left columns u >= 19.005 with a full window.
constexpr int kW = 640, kH = 480, kR = 5;
constexpr double kB = 120, kF = 513.5, kZ = 4400;

TEST(EvalView, ABoxInsideTheStereoViewIsWhole) {
  EXPECT_TRUE(wholly_in_stereo_view(20, 10, 40, 100, kZ, kW, kH, kB, kF, kR));
  EXPECT_TRUE(wholly_in_stereo_view(300, 200, 40, 100, kZ, kW, kH, kB, kF, kR));
}

TEST(EvalView, TheLeftStripTheRightCameraCannotSeeIsNotWhole) {
  // Clear of the image border (x >= 1) but left of d + r = 19.005.
  for (int x = 1; x <= 19; ++x) EXPECT_FALSE(wholly_in_stereo_view(x, 10, 40, 100, kZ, kW, kH, kB, kF, kR)) << x;
  // Farther away the strip is narrower: at z = 12 m, d = 5.135 px, so x = 11 is whole.
  EXPECT_TRUE(wholly_in_stereo_view(11, 10, 40, 100, 12000, kW, kH, kB, kF, kR));
  EXPECT_FALSE(wholly_in_stereo_view(10, 10, 40, 100, 12000, kW, kH, kB, kF, kR));
}

TEST(EvalView, BoxesTouchingAnyBorderOrEmptyAreNotWhole) {
  EXPECT_FALSE(wholly_in_stereo_view(300, 0, 40, 100, kZ, kW, kH, kB, kF, kR));    // top row
  EXPECT_FALSE(wholly_in_stereo_view(600, 10, 40, 100, kZ, kW, kH, kB, kF, kR));   // right edge
  EXPECT_FALSE(wholly_in_stereo_view(300, 380, 40, 100, kZ, kW, kH, kB, kF, kR));  // bottom edge
  EXPECT_FALSE(wholly_in_stereo_view(300, 10, 0, 100, kZ, kW, kH, kB, kF, kR));    // not visible
  EXPECT_FALSE(wholly_in_stereo_view(300, 10, 40, 100, 0, kW, kH, kB, kF, kR));    // no depth
}

}  // namespace
