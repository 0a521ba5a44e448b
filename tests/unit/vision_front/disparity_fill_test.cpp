// tests/unit/vision_front/disparity_fill_test.cpp — full-frame post-pass: gaps take the far side, speckles go, borders, limits.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "firmware/disparity_fill.hpp"

namespace {

using namespace hc::fw;

constexpr int kW = 40, kH = 30;

struct Disp {
  std::vector<std::uint16_t> v = std::vector<std::uint16_t>(static_cast<std::size_t>(kW) * kH, 0);
  std::uint16_t& at(int x, int y) { return v[static_cast<std::size_t>(y) * kW + x]; }
  ImageView<std::uint16_t> view() { return {v.data(), kW, kH, kW, 1}; }
  void fill_rect(int x0, int y0, int x1, int y1, std::uint16_t d) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) at(x, y) = d;
  }
};

// Only the row/column gap fill (no speckles, no borders), max_gap px.
DisparityFillParams gaps_only(int max_gap) {
  DisparityFillParams p;
  p.median_radius = 0;
  p.speckle_max_px = 0;
  p.borders = false;
  p.max_gap_px = max_gap;
  return p;
}

TEST(DisparityFill, GapBetweenAgreeingNeighboursIsFilledWithTheSmaller) {
  Disp d;
  d.fill_rect(0, 0, kW - 1, kH - 1, 8 * 16);
  for (int y = 0; y < kH; ++y) d.at(kW - 1, y) = 8 * 16 + 5;  // the right side 5/16 px nearer
  d.fill_rect(10, 5, 15, 5, 0);                                  // a 6-pixel hole in row 5
  d.at(16, 5) = 8 * 16 + 5;
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, gaps_only(16)));
  const DisparityFill::Counts c = f.apply(d.view());
  EXPECT_EQ(c.filled_px, 6u);
  for (int x = 10; x <= 15; ++x) EXPECT_EQ(d.at(x, 5), 8 * 16) << x;
}

TEST(DisparityFill, GapAtADepthEdgeTakesTheFarSide) {
  // Background at 4 px left, an object at 12 px right, a 7-pixel occlusion hole between them.
  Disp d;
  d.fill_rect(0, 0, 19, kH - 1, 4 * 16);
  d.fill_rect(20, 0, kW - 1, kH - 1, 12 * 16);
  d.fill_rect(13, 0, 19, kH - 1, 0);  // occluded: seen by the left camera only
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, gaps_only(16)));
  f.apply(d.view());
  for (int y = 0; y < kH; ++y)
    for (int x = 13; x <= 19; ++x) ASSERT_EQ(d.at(x, y), 4 * 16) << x << "," << y;
  EXPECT_EQ(d.at(20, 3), 12 * 16);  // the object itself is untouched
  // The same hole the other way round (object on the left) also takes the far side.
  Disp e;
  e.fill_rect(0, 0, 12, kH - 1, 12 * 16);
  e.fill_rect(20, 0, kW - 1, kH - 1, 4 * 16);
  ASSERT_TRUE(f.init(kW, kH, gaps_only(16)));
  f.apply(e.view());
  EXPECT_EQ(e.at(16, 9), 4 * 16);
}

TEST(DisparityFill, GapLongerThanTheLimitStaysEmpty) {
  Disp d;
  d.fill_rect(0, 0, kW - 1, kH - 1, 6 * 16);
  d.fill_rect(5, 0, 5 + 17, kH - 1, 0);  // 18 wide, every row: no column path either
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, gaps_only(16)));
  EXPECT_EQ(f.apply(d.view()).filled_px, 0u);
  EXPECT_EQ(d.at(10, 10), 0);
  ASSERT_TRUE(f.init(kW, kH, gaps_only(18)));
  f.apply(d.view());
  EXPECT_EQ(d.at(10, 10), 6 * 16);
}

TEST(DisparityFill, ColumnsFillWhatRowsCannot) {
  Disp d;
  d.fill_rect(0, 0, kW - 1, kH - 1, 6 * 16);
  d.fill_rect(0, 10, kW - 1, 12, 0);  // three whole rows missing: no row has a neighbour
  DisparityFillParams p = gaps_only(16);
  p.vertical = false;
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, p));
  f.apply(d.view());
  EXPECT_EQ(d.at(7, 11), 0);
  p.vertical = true;
  ASSERT_TRUE(f.init(kW, kH, p));
  f.apply(d.view());
  EXPECT_EQ(d.at(7, 11), 6 * 16);
}

TEST(DisparityFill, IsolatedSpeckleIsRemovedAndNotUsedToFill) {
  Disp d;
  d.fill_rect(0, 0, kW - 1, kH - 1, 5 * 16);
  d.fill_rect(20, 10, 22, 12, 14 * 16);  // 9-pixel island 9 px nearer than its surround: a mismatch
  d.fill_rect(2, 2, 9, 9, 9 * 16);       // 64-pixel blob: a real object, kept
  DisparityFillParams p;
  p.median_radius = 0;
  p.speckle_max_px = 20;
  p.max_gap_px = 0;
  p.borders = false;
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, p));
  const DisparityFill::Counts c = f.apply(d.view());
  EXPECT_EQ(c.speckle_px, 9u);
  EXPECT_EQ(d.at(21, 11), 0);
  EXPECT_EQ(d.at(5, 5), 9 * 16);
  EXPECT_EQ(d.at(0, 0), 5 * 16);
  // With the gap fill on, the removed island's hole takes the surround, not the island's value.
  d.fill_rect(20, 10, 22, 12, 14 * 16);
  p.max_gap_px = 16;
  ASSERT_TRUE(f.init(kW, kH, p));
  f.apply(d.view());
  EXPECT_EQ(d.at(21, 11), 5 * 16);
}

TEST(DisparityFill, SpeckleToleranceJoinsASlantedSurface) {
  // A surface whose disparity grows 1/16 px per column is one blob (neighbours within 1 px), even
  // though its two ends differ by far more than 1 px.
  Disp d;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < kW; ++x) d.at(x, y) = static_cast<std::uint16_t>(16 + 8 * x);
  DisparityFillParams p;
  p.median_radius = 0;
  p.speckle_max_px = 100;  // the surface has 160 pixels
  p.max_gap_px = 0;
  p.borders = false;
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, p));
  EXPECT_EQ(f.apply(d.view()).speckle_px, 0u);
  p.speckle_diff_q4 = 4;  // stricter than the slope: every pixel is its own blob
  ASSERT_TRUE(f.init(kW, kH, p));
  EXPECT_EQ(f.apply(d.view()).speckle_px, 160u);
}

TEST(DisparityFill, BordersTakeTheirOneNeighbourOnlyWhenAsked) {
  Disp d;
  d.fill_rect(6, 5, kW - 4, kH - 6, 7 * 16);  // the matcher leaves the borders empty
  DisparityFillParams p = gaps_only(16);
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, p));
  f.apply(d.view());
  EXPECT_EQ(d.at(0, 10), 0);
  EXPECT_EQ(d.at(20, 0), 0);
  p.borders = true;
  ASSERT_TRUE(f.init(kW, kH, p));
  f.apply(d.view());
  EXPECT_EQ(d.at(0, 10), 7 * 16);
  EXPECT_EQ(d.at(kW - 1, 10), 7 * 16);
  EXPECT_EQ(d.at(20, 0), 7 * 16);
  EXPECT_EQ(d.at(0, kH - 1), 7 * 16);
}

// Only the median, radius r.
DisparityFillParams median_only(int r) {
  DisparityFillParams p;
  p.median_radius = r;
  p.speckle_max_px = 0;
  p.max_gap_px = 0;
  p.borders = false;
  return p;
}

TEST(DisparityFill, MedianReplacesAnOutlierKeepsAStepAndFillsNothing) {
  Disp d;
  d.fill_rect(0, 0, 19, kH - 1, 5 * 16);
  d.fill_rect(20, 0, kW - 1, kH - 1, 11 * 16);  // a depth step at x = 20
  d.at(8, 8) = 13 * 16;                          // one-pixel mismatch
  d.at(30, 9) = 11 * 16 + 30;                    // sub-pixel noise on the near surface
  d.fill_rect(8, 20, 9, 21, 0);                  // a hole: the median does not fill
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, median_only(2)));
  const DisparityFill::Counts c = f.apply(d.view());
  EXPECT_EQ(c.median_px, 2u);
  EXPECT_EQ(d.at(8, 8), 5 * 16);
  EXPECT_EQ(d.at(30, 9), 11 * 16);
  EXPECT_EQ(d.at(19, 10), 5 * 16);  // the step stays where it was, on both sides
  EXPECT_EQ(d.at(20, 10), 11 * 16);
  EXPECT_EQ(d.at(8, 20), 0);
  EXPECT_EQ(c.filled_px, 0u);
}

TEST(DisparityFill, MedianOfAnEvenCountIsTheMeanOfTheMiddleTwo) {
  // A pixel with three valid neighbours in its 3x3 window: four values 16, 32, 48, 64 -> 40.
  Disp d;
  d.at(10, 10) = 16;
  d.at(11, 10) = 32;
  d.at(10, 11) = 48;
  d.at(11, 11) = 64;
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, median_only(1)));
  f.apply(d.view());
  EXPECT_EQ(d.at(10, 10), 40);
  EXPECT_EQ(d.at(11, 11), 40);
}

TEST(DisparityFill, WinnersAtTheBorderTruncatedEndOfTheSearchAreRemoved) {
  // Matcher r = 5, 16 disparities: column x could only try d <= x - 5, up to x = 19.
  Disp d;
  d.at(7, 3) = 2 * 16;       // d = x - r: the last one tried, not known to be a minimum
  d.at(8, 3) = 3 * 16 + 7;   // rounds to 3 = x - r
  d.at(9, 3) = 3 * 16;       // below x - r = 4: a real minimum, kept
  d.at(20, 3) = 15 * 16;     // x - r = 15 = max_disparity - 1: the search was complete there, kept
  DisparityFillParams p = median_only(0);
  p.matcher_radius = 5;
  p.matcher_max_disparity = 16;
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, p));
  EXPECT_EQ(f.apply(d.view()).truncated_px, 2u);
  EXPECT_EQ(d.at(7, 3), 0);
  EXPECT_EQ(d.at(8, 3), 0);
  EXPECT_EQ(d.at(9, 3), 3 * 16);
  EXPECT_EQ(d.at(20, 3), 15 * 16);
  // Off (max_disparity 0): nothing removed.
  d.at(7, 3) = 2 * 16;
  p.matcher_max_disparity = 0;
  ASSERT_TRUE(f.init(kW, kH, p));
  EXPECT_EQ(f.apply(d.view()).truncated_px, 0u);
  EXPECT_EQ(d.at(7, 3), 2 * 16);
}

TEST(DisparityFill, AllOffChangesNothingAndBadInputIsRefused) {
  Disp d;
  d.fill_rect(0, 0, kW - 1, kH - 1, 3 * 16);
  d.fill_rect(10, 10, 12, 10, 0);
  d.at(30, 20) = 11 * 16;
  const std::vector<std::uint16_t> before = d.v;
  DisparityFillParams p;
  p.median_radius = 0;
  p.speckle_max_px = 0;
  p.max_gap_px = 0;
  p.borders = false;
  DisparityFill f;
  ASSERT_TRUE(f.init(kW, kH, p));
  const DisparityFill::Counts c = f.apply(d.view());
  EXPECT_EQ(c.filled_px + c.speckle_px, 0u);
  EXPECT_EQ(d.v, before);
  // Wrong size: untouched.
  ASSERT_TRUE(f.init(kW + 1, kH, DisparityFillParams{}));
  f.apply(d.view());
  EXPECT_EQ(d.v, before);
  p.max_gap_px = -1;
  EXPECT_FALSE(f.init(kW, kH, p));
  p.max_gap_px = 0;
  p.median_radius = 4;  // 9x9: more than the median's fixed array holds
  EXPECT_FALSE(f.init(kW, kH, p));
  EXPECT_FALSE(f.init(0, kH, DisparityFillParams{}));
}

}  // namespace
