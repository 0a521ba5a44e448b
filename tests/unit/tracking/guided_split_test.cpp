// tests/unit/tracking/guided_split_test.cpp — cutting a candidate between the predictions of the tracks inside it.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "firmware/guided_split.hpp"
#include "firmware/split.hpp"

namespace hc::fw {
namespace {

constexpr int kW = 200, kH = 120;
// 8 px disparity, f = 400 px, b = 120 mm: 1 px = 15 mm at this depth; a 30 px person is 450 mm wide.
const StereoGeometry kGeo = StereoGeometry::make(120, 400, 100, 60);

struct DispImage {
  std::vector<std::uint16_t> px = std::vector<std::uint16_t>(kW * kH, 0);
  void person(int u0, int w, int v0, int h, std::uint16_t d_q4) {
    for (int y = v0; y < v0 + h; ++y)
      for (int x = u0; x < u0 + w; ++x) px[y * kW + x] = d_q4;
  }
  ImageView<const std::uint16_t> view() const { return {px.data(), kW, kH, kW, 1}; }
  int count() const { return static_cast<int>(std::count_if(px.begin(), px.end(), [](std::uint16_t v) { return v; })); }
};

// The whole foreground as one candidate (as the labeler and measure_region make it).
Measurement whole(const DispImage& img) {
  const Region r = piece_stats(img.view(), 0, kW - 1, 0, kH - 1, 1, 0xffff);
  Measurement m;
  EXPECT_TRUE(measure_region(kGeo, LabelParams{}, r, m));
  return m;
}

TrackPrediction at(int u_px, int v_px, int d_q4) { return {u_px * 16, v_px * 16, d_q4 * 16}; }

GuidedSplitParams on() { return GuidedSplitParams{}; }  // the shipped defaults: on

// Two people side by side, touching: centres 40 px (600 mm) apart, one box 1200 mm wide.
DispImage pair() {
  DispImage img;
  img.person(50, 40, 20, 90, 128);
  img.person(90, 40, 22, 88, 128);
  return img;
}

TEST(GuidedSplit, TwoTracksInOneCandidateGetAPieceEach) {
  const DispImage img = pair();
  Measurement meas[4] = {whole(img)};
  ASSERT_GE(meas[0].width_mm, 1100);
  const TrackPrediction pred[2] = {at(110, 60, 128), at(70, 60, 128)};  // not in column order
  std::uint32_t cuts = 0;
  const int n = split_by_tracks(kGeo, LabelParams{}, on(), img.view(), pred, 2, meas, 1, 4, &cuts);
  ASSERT_EQ(n, 2);
  EXPECT_EQ(cuts, 1u);
  std::vector<int> centres = {meas[0].u_q4 / 16, meas[1].u_q4 / 16};
  std::sort(centres.begin(), centres.end());
  EXPECT_NEAR(centres[0], 70, 3);
  EXPECT_NEAR(centres[1], 110, 3);
  EXPECT_EQ(meas[0].n_px + meas[1].n_px, img.count()) << "every pixel lands in exactly one piece";
  for (int i = 0; i < n; ++i) EXPECT_NEAR(meas[i].width_mm, 600, 60) << i;
}

TEST(GuidedSplit, NoCutWithoutTwoSeparateTracksAtItsDepth) {
  const DispImage img = pair();
  const Measurement m0 = whole(img);
  const auto run = [&](const std::vector<TrackPrediction>& pred, GuidedSplitParams p, int capacity = 4) {
    Measurement meas[4] = {m0};
    return split_by_tracks(kGeo, LabelParams{}, p, img.view(), pred.data(), static_cast<int>(pred.size()), meas, 1,
                           capacity);
  };
  EXPECT_EQ(run({at(70, 60, 128), at(110, 60, 128)}, on()), 2) << "the control: this cuts";
  EXPECT_EQ(run({at(70, 60, 128)}, on()), 1) << "one track";
  EXPECT_EQ(run({at(80, 60, 128), at(92, 60, 128)}, on()), 1) << "12 px = 180 mm apart: one person";
  EXPECT_EQ(run({at(70, 60, 128), at(110, 60, 128 + 20)}, on()), 1) << "the second is 1.25 px nearer";
  EXPECT_EQ(run({at(70, 60, 128), at(110, 115, 128)}, on()), 1) << "the second is below the box";
  EXPECT_EQ(run({at(70, 60, 128), at(110, 60, 128)}, on(), 1), 1) << "no room for a second piece";
  GuidedSplitParams off;
  off.enabled = false;
  EXPECT_EQ(run({at(70, 60, 128), at(110, 60, 128)}, off), 1) << "disabled";
  GuidedSplitParams wide = on();
  wide.min_width_mm = 1300;
  EXPECT_EQ(run({at(70, 60, 128), at(110, 60, 128)}, wide), 1) << "narrower than min_width_mm";
}

TEST(GuidedSplit, APieceThatIsNoPersonKeepsTheCandidateWhole) {
  DispImage img;
  img.person(50, 40, 20, 90, 128);
  img.person(90, 12, 100, 10, 128);  // a bag at the feet, 180 x 150 mm
  Measurement meas[4] = {whole(img)};
  const TrackPrediction pred[2] = {at(70, 60, 128), at(96, 104, 128)};
  EXPECT_EQ(split_by_tracks(kGeo, LabelParams{}, on(), img.view(), pred, 2, meas, 1, 4), 1);
  EXPECT_EQ(meas[0].n_px, img.count());
}

TEST(GuidedSplit, PredictionsAreWhereTheTrackerWillLook) {
  Tracker t;
  TrackParams tp;
  tp.birth_hits = 1;
  ASSERT_TRUE(t.init(tp, kGeo, 30));
  Measurement m;
  m.u_q4 = 70 * 16;
  m.v_q4 = 60 * 16;
  m.d_q8 = 8 * 256;
  ASSERT_TRUE(measure_point_q8(kGeo, m.u_q4, m.v_q4, m.d_q8, m.x_mm, m.y_mm, m.z_mm));
  m.width_mm = 450;
  m.height_mm = 1700;
  for (int i = 0; i < 5; ++i) t.step(&m, 1);
  TrackPrediction pred[4];
  ASSERT_EQ(t.predictions(pred, 4, 0), 1);
  EXPECT_NEAR(pred[0].u_q4, m.u_q4, 4);
  EXPECT_NEAR(pred[0].v_q4, m.v_q4, 4);
  EXPECT_NEAR(pred[0].d_q8, m.d_q8, 16);
  t.step(nullptr, 0);  // one miss: excluded at max_misses 0, included at 1
  EXPECT_EQ(t.predictions(pred, 4, 0), 0);
  EXPECT_EQ(t.predictions(pred, 4, 1), 1);
  EXPECT_EQ(t.predictions(pred, 0, 1), 0) << "capacity";
}

}  // namespace
}  // namespace hc::fw
