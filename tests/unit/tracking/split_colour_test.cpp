// tests/unit/tracking/split_colour_test.cpp — region splitting between people side by side; a region's mean colour.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "firmware/split.hpp"

namespace hc::fw {
namespace {

constexpr int kW = 200, kH = 120;

struct DispImage {
  std::vector<std::uint16_t> px = std::vector<std::uint16_t>(kW * kH, 0);
  // A person-shaped blob: a column band of width w with a narrower head on top.
  void person(int u0, int w, int v0, int h, std::uint16_t d_q4) {
    for (int y = v0; y < v0 + h; ++y) {
      const bool head = y < v0 + h / 6;
      for (int x = u0; x < u0 + w; ++x)
        if (!head || (x >= u0 + w / 4 && x < u0 + w - w / 4)) px[y * kW + x] = d_q4;
    }
  }
  ImageView<const std::uint16_t> view() const { return {px.data(), kW, kH, kW, 1}; }
};

Region whole(const DispImage& img) {
  Region r;
  r.min_u = kW;
  r.min_v = kH;
  r.max_u = r.max_v = -1;
  long su = 0, sv = 0, sd = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (img.px[y * kW + x]) {
        ++r.n_px;
        su += x, sv += y, sd += img.px[y * kW + x];
        r.min_u = std::min<std::int16_t>(r.min_u, x), r.max_u = std::max<std::int16_t>(r.max_u, x);
        r.min_v = std::min<std::int16_t>(r.min_v, y), r.max_v = std::max<std::int16_t>(r.max_v, y);
      }
  r.cog_u_q4 = static_cast<std::int32_t>(su * 16 / r.n_px);
  r.cog_v_q4 = static_cast<std::int32_t>(sv * 16 / r.n_px);
  r.disparity_q8 = static_cast<std::int32_t>(sd * 16 / r.n_px);
  return r;
}

// 8 px disparity, f = 400 px, b = 120 mm: 1 px = 15 mm at this depth; a 36 px person is 540 mm wide.
const StereoGeometry kGeo = StereoGeometry::make(120, 400, 100, 60);

TEST(Split, ThreePeopleSideBySideBecomeThreePieces) {
  DispImage img;
  img.person(40, 36, 20, 90, 128);
  img.person(76, 36, 24, 86, 130);  // touching: one connected region
  img.person(112, 36, 18, 92, 127);
  Region regions[8] = {whole(img)};
  const int n = split_wide_regions(kGeo, img.view(), SplitParams{}, regions, 1, 8);
  ASSERT_EQ(n, 3);
  std::vector<int> centres;
  for (int i = 0; i < n; ++i) centres.push_back(regions[i].cog_u_q4 / 16);
  std::sort(centres.begin(), centres.end());
  EXPECT_NEAR(centres[0], 58, 4);
  EXPECT_NEAR(centres[1], 94, 4);
  EXPECT_NEAR(centres[2], 130, 4);
  int total = 0;
  for (int i = 0; i < n; ++i) total += regions[i].n_px;
  EXPECT_EQ(total, whole(img).n_px) << "every pixel lands in exactly one piece";
}

TEST(Split, OnePersonAndAFullTableStayWhole) {
  DispImage img;
  img.person(60, 36, 20, 90, 128);
  Region regions[4] = {whole(img)};
  EXPECT_EQ(split_wide_regions(kGeo, img.view(), SplitParams{}, regions, 1, 4), 1);
  EXPECT_EQ(regions[0].n_px, whole(img).n_px);
  DispImage two;
  two.person(40, 36, 20, 90, 128);
  two.person(76, 36, 20, 90, 128);
  Region full[1] = {whole(two)};
  EXPECT_EQ(split_wide_regions(kGeo, two.view(), SplitParams{}, full, 1, 1), 1) << "no room for a second piece";
  EXPECT_EQ(full[0].n_px, whole(two).n_px);
}

TEST(Split, APersonBehindAnotherSeenOverTheirShoulderBecomesTwoRegions) {
  // 6.0 m in front (8 px), 7.0 m behind (110/16 = 6.9 px, 1 m farther) and higher in the image:
  // one connected region (the disparities are within the labeler's step), two people.
  DispImage img;
  img.person(60, 36, 15, 80, 110);
  img.person(58, 40, 50, 70, 128);  // in front: hides the lower body of the one behind
  SplitParams p;
  p.split_depth_mm = 600;
  Region regions[4] = {whole(img)};
  const int n = split_depth_layers(kGeo, img.view(), p, regions, 1, 4);
  ASSERT_EQ(n, 2);
  // regions[0] is the lower (nearer) part, regions[1] the upper (farther) one.
  EXPECT_NEAR(regions[0].disparity_q8 / 16, 128, 1);
  EXPECT_NEAR(regions[1].disparity_q8 / 16, 110, 1);
  EXPECT_EQ(regions[1].min_v, 15);
  EXPECT_EQ(regions[1].max_v, 49) << "the upper part ends above the cut";
  EXPECT_EQ(regions[0].min_v, 50);
  // The one in front is whole; of the one behind, what shows beside the front one's head is left out.
  int front = 0, behind_above_cut = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      front += img.px[y * kW + x] == 128;
      behind_above_cut += img.px[y * kW + x] == 110 && y < 50;
    }
  EXPECT_EQ(regions[0].n_px, front);
  EXPECT_EQ(regions[1].n_px, behind_above_cut);
  // Off, or no room for the second part: left whole.
  Region again[1] = {whole(img)};
  EXPECT_EQ(split_depth_layers(kGeo, img.view(), p, again, 1, 1), 1);
  EXPECT_EQ(again[0].n_px, whole(img).n_px);
  p.split_depth_mm = 0;
  EXPECT_EQ(split_depth_layers(kGeo, img.view(), p, again, 1, 4), 1);
}

TEST(Split, TheDepthCutFallsBetweenThePeopleNotAtANoisyHairline) {
  // As above, but the top 4 rows of the one behind came out 1.25 px lower still (noise on a few
  // rows of hair). The largest raw step in mean disparity is under those rows; the cut must still
  // fall where the one in front begins (the largest between-part variance).
  DispImage img;
  img.person(60, 36, 15, 80, 110);
  img.person(58, 40, 50, 70, 128);
  for (int y = 15; y < 19; ++y)
    for (int x = 0; x < kW; ++x)
      if (img.px[y * kW + x]) img.px[y * kW + x] = 90;
  SplitParams p;
  p.split_depth_mm = 600;
  p.tolerance_q4 = 40;  // the hairline rows are members of the region
  Region regions[4] = {whole(img)};
  ASSERT_EQ(split_depth_layers(kGeo, img.view(), p, regions, 1, 4), 2);
  EXPECT_EQ(regions[1].max_v, 49) << "the upper part is the one behind, down to the front one's head";
  EXPECT_EQ(regions[0].min_v, 50);
  EXPECT_NEAR(regions[0].disparity_q8 / 16, 128, 1);
  EXPECT_NEAR(regions[1].disparity_q8 / 16, 110, 3);
}

// One person under a camera tilted down: the head is nearer than the feet, so disparity grows toward
// the top (7.0 px at the feet to 8.6 px at the head, 6.9 m to 5.6 m).
DispImage tilted_person() {
  DispImage img;
  img.person(60, 36, 20, 90, 0);
  for (int y = 20; y < 110; ++y)
    for (int x = 60; x < 96; ++x)
      if (img.px[y * kW + x] == 0 && (y >= 35 || (x >= 69 && x < 87))) img.px[y * kW + x] = 1;
  for (int y = 20; y < 110; ++y)
    for (int x = 0; x < kW; ++x)
      if (img.px[y * kW + x]) img.px[y * kW + x] = static_cast<std::uint16_t>(138 - (y - 20) * 26 / 90);
  return img;
}

TEST(Split, OnePersonUnderATiltedCameraIsNotCutByDepth) {
  const DispImage img = tilted_person();
  SplitParams p;
  p.split_depth_mm = 600;
  Region regions[4] = {whole(img)};
  EXPECT_EQ(split_depth_layers(kGeo, img.view(), p, regions, 1, 4), 1);
  EXPECT_EQ(regions[0].n_px, whole(img).n_px);
}

// Two people side by side, the right one 1 m nearer and partly in front of the left one, joined by
// the ramp of disparities a matcher's window smears across the occlusion edge; 840 mm wide in all,
// under split_width_mm, and not layered by rows.
DispImage side_by_side_with_ramp() {
  DispImage img;
  img.person(40, 36, 20, 90, 110);  // 6.98 m
  img.person(60, 36, 22, 90, 128);  // 6.00 m, drawn over the left one's right part
  for (int y = 0; y < kH; ++y)
    for (int x = 58; x < 64; ++x)
      if (img.px[y * kW + x]) img.px[y * kW + x] = static_cast<std::uint16_t>(110 + (x - 57) * 3);
  return img;
}

TEST(Split, TwoPeopleSideBySideAtDifferentDepthsBecomeTwoRegions) {
  const DispImage img = side_by_side_with_ramp();
  SplitParams p;
  p.side_depth_mm = 600;
  Region regions[4] = {whole(img)};
  ASSERT_EQ(split_depth_sides(kGeo, img.view(), p, regions, 1, 4), 2);
  // regions[0] is the left part, regions[1] the right one; each at its own person's disparity.
  EXPECT_NEAR(regions[0].disparity_q8 / 16.0, 110, 2);
  EXPECT_NEAR(regions[1].disparity_q8 / 16.0, 128, 2);
  EXPECT_LE(regions[0].max_u, 63);
  EXPECT_GE(regions[1].min_u, 58);
  EXPECT_LT(regions[0].max_u, regions[1].min_u) << "the parts do not share a column";
  // The centres: the left person's visible part (columns 40..~60) and the right person (60..95).
  EXPECT_NEAR(regions[0].cog_u_q4 / 16.0, 49, 3);
  EXPECT_NEAR(regions[1].cog_u_q4 / 16.0, 78, 3);
  // Off, or no room for the second part: left whole.
  Region again[1] = {whole(img)};
  EXPECT_EQ(split_depth_sides(kGeo, img.view(), p, again, 1, 1), 1);
  EXPECT_EQ(again[0].n_px, whole(img).n_px);
  p.side_depth_mm = 0;
  EXPECT_EQ(split_depth_sides(kGeo, img.view(), p, again, 1, 4), 1);
}

TEST(Split, AFarPersonsNoisyHalvesAreNotCutBySide) {
  // 16 m away (3 px) the left half came out 0.25 px higher than the right: 1.2 m of depth, but
  // only a quarter pixel, the matcher's error. The step floor keeps the person whole; without it
  // the region would be cut.
  DispImage img;
  img.person(60, 36, 20, 90, 48);
  for (int y = 0; y < kH; ++y)
    for (int x = 60; x < 78; ++x)
      if (img.px[y * kW + x]) img.px[y * kW + x] = 52;
  SplitParams p;
  p.side_depth_mm = 600;
  p.side_min_step_q4 = 6;
  Region regions[4] = {whole(img)};
  EXPECT_EQ(split_depth_sides(kGeo, img.view(), p, regions, 1, 4), 1);
  EXPECT_EQ(regions[0].n_px, whole(img).n_px);
  p.side_min_step_q4 = 0;
  EXPECT_EQ(split_depth_sides(kGeo, img.view(), p, regions, 1, 4), 2) << "the floor is what keeps it whole";
}

TEST(Split, OnePersonUnderATiltedCameraIsNotCutBySide) {
  // Its columns hold the same rows, so left and right do not differ in depth.
  const DispImage img = tilted_person();
  SplitParams p;
  p.side_depth_mm = 600;
  Region regions[4] = {whole(img)};
  EXPECT_EQ(split_depth_sides(kGeo, img.view(), p, regions, 1, 4), 1);
}

// A scene rendered from real geometry: a camera 4 m above the floor tilted down 30 deg (f = 200 px,
// so 1 px is 30 mm at 6 m) looks at upright people, each the front face of a box 450 mm wide,
// sampled every 5 mm and z-buffered into a disparity image (1/16 px).
struct TiltedScene {
  static constexpr double kTiltDeg = 30, kCameraHeightMm = 4000, kFocalPx = 200, kBaselineMm = 120;
  DispImage img;
  std::vector<double> zbuf = std::vector<double>(kW * kH, 1e18);
  static double c() { return std::cos(kTiltDeg * M_PI / 180); }
  static double s() { return std::sin(kTiltDeg * M_PI / 180); }
  // A person standing at floor distance forward_mm, lateral x_mm, height_mm tall.
  void person(double x_mm, double forward_mm, double height_mm) {
    for (double hx = -225; hx <= 225; hx += 5)
      for (double hz = 0; hz <= height_mm; hz += 5) {
        // camera frame: x right, y down, z along the optical axis; up = (0, -c, -s), fwd = (0, -s, c)
        const double X = x_mm + hx, up = hz - kCameraHeightMm;
        const double y = -s() * forward_mm - c() * up, z = c() * forward_mm - s() * up;
        const int u = static_cast<int>(std::lround(100 + kFocalPx * X / z));
        const int v = static_cast<int>(std::lround(60 + kFocalPx * y / z));
        if (u < 0 || u >= kW || v < 0 || v >= kH || z >= zbuf[v * kW + u]) continue;
        zbuf[v * kW + u] = z;
        img.px[v * kW + u] = static_cast<std::uint16_t>(std::lround(16 * kBaselineMm * kFocalPx / z));
      }
  }
  static StereoGeometry geometry() { return StereoGeometry::make(kBaselineMm, kFocalPx, 100, 60); }
  static void set_up(SplitParams& p) {
    const std::int32_t up_q12[3] = {0, static_cast<std::int32_t>(std::lround(-4096 * c())),
                                    static_cast<std::int32_t>(std::lround(-4096 * s()))};
    set_floor_forward(up_q12, p);
  }
};

TEST(Split, UnderATiltTheOneBehindIsCutByTheirDistanceAlongTheFloor) {
  // A child (1.1 m) 6.0 m away along the floor, an adult (1.8 m) 700 mm behind them: the adult's
  // head and shoulders show above the child. In camera z the visible parts are under 600 mm apart
  // (the adult's upper body is nearer along the tilted axis than their feet); along the floor they
  // are 700 mm apart.
  TiltedScene sc;
  sc.person(0, 6700, 1800);
  sc.person(0, 6000, 1100);
  const StereoGeometry g = TiltedScene::geometry();
  SplitParams p;
  p.split_depth_mm = 600;
  p.tolerance_q4 = 24;
  Region level[4] = {whole(sc.img)};
  EXPECT_EQ(split_depth_layers(g, sc.img.view(), p, level, 1, 4), 1)
      << "compared in camera z (a level camera's up), the gap is under 600 mm";
  TiltedScene::set_up(p);
  Region regions[4] = {whole(sc.img)};
  ASSERT_EQ(split_depth_layers(g, sc.img.view(), p, regions, 1, 4), 2);
  // regions[0] is the lower (nearer) part: the child; regions[1] the adult's upper body.
  const auto z_of = [](const Region& r) { return 16.0 * TiltedScene::kBaselineMm * TiltedScene::kFocalPx * 16 / r.disparity_q8; };
  const double z_child_mid = TiltedScene::c() * 6000 - TiltedScene::s() * (550 - 4000);
  EXPECT_NEAR(z_of(regions[0]), z_child_mid, 150);
  EXPECT_GT(z_of(regions[1]), z_of(regions[0]) + 200);
  EXPECT_LT(regions[1].cog_v_q4, regions[0].cog_v_q4);
}

TEST(Split, AnUprightPersonUnderATiltIsNotCutAlongTheFloor) {
  // One adult 6 m away: head to feet their disparity grows by a third (the head is 0.9 m nearer in
  // camera z), but along the floor every row is at 6 m.
  TiltedScene sc;
  sc.person(0, 6000, 1800);
  SplitParams p;
  p.split_depth_mm = 600;
  p.side_depth_mm = 600;
  TiltedScene::set_up(p);
  p.tolerance_q4 = 40;  // every row is a member, head to feet
  Region regions[4] = {whole(sc.img)};
  EXPECT_EQ(split_depth_layers(TiltedScene::geometry(), sc.img.view(), p, regions, 1, 4), 1);
  EXPECT_EQ(split_depth_sides(TiltedScene::geometry(), sc.img.view(), p, regions, 1, 4), 1);
}

}  // namespace
}  // namespace hc::fw

#include "firmware/region_colour.hpp"

namespace hc::fw {
namespace {

TEST(RegionColour, MeanOfThePixelsAtTheMeasurementsDepthOnly) {
  constexpr int w = 20, h = 10;
  std::vector<std::uint8_t> rgb(w * h * 3, 0);
  std::vector<std::uint16_t> d(w * h, 0);
  for (int y = 2; y < 8; ++y)
    for (int x = 4; x < 16; ++x) {
      const bool person = x < 10;  // the right half of the box is someone farther away
      d[y * w + x] = person ? 64 : 40;
      std::uint8_t* p = &rgb[(y * w + x) * 3];
      p[0] = person ? 180 : 10;
      p[1] = person ? (x % 2 ? 100 : 60) : 10;
      p[2] = 20;
    }
  Measurement m;
  m.d_q8 = 64 * 16;
  m.min_u = 4, m.max_u = 15, m.min_v = 2, m.max_v = 7;
  region_colour({rgb.data(), w, h, w * 3, 3}, {d.data(), w, h, w, 1}, m);
  ASSERT_TRUE(m.has_colour);
  EXPECT_EQ(m.rgb[0], 180);
  EXPECT_EQ(m.rgb[1], 80);
  EXPECT_EQ(m.rgb[2], 20);
  m.d_q8 = 100 * 16;  // nothing at that depth
  region_colour({rgb.data(), w, h, w * 3, 3}, {d.data(), w, h, w, 1}, m);
  EXPECT_FALSE(m.has_colour);
}

}  // namespace
}  // namespace hc::fw
