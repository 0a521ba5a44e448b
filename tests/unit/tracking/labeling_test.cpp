// tests/unit/tracking/labeling_test.cpp — disparity-aware labeling, its full-table behaviour, and Eqs. (2)-(3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "firmware/labeling.hpp"

namespace hc::fw {
namespace {

struct Disp {
  int w, h;
  std::vector<std::uint16_t> px;
  Disp(int w_, int h_) : w(w_), h(h_), px(static_cast<std::size_t>(w_) * h_, 0) {}
  void rect(int x0, int y0, int x1, int y1, int d_q4) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) px[static_cast<std::size_t>(y) * w + x] = static_cast<std::uint16_t>(d_q4);
  }
  ImageView<const std::uint16_t> view() const { return {px.data(), w, h, w, 1}; }
};

TEST(TrackLabeling, SeparatesAdjacentPeopleAtDifferentDepths) {
  auto lab = std::make_unique<Labeler>();
  LabelParams p;
  p.min_fragment_px = 10;
  ASSERT_TRUE(lab->init(64, 48, p));
  Disp d(64, 48);
  d.rect(10, 5, 19, 40, 20 * 16);  // near person
  d.rect(20, 5, 29, 40, 12 * 16);  // touching, farther away
  d.rect(40, 5, 49, 40, 20 * 16);  // same depth as the first, not touching
  d.rect(50, 5, 52, 40, 20 * 16 + 8);  // touching the third, disparity within the step: joins it
  d.rect(60, 0, 61, 1, 20 * 16);   // 4 px: noise, below min_region_px
  Region r[8];
  const int n = lab->label(d.view(), r, 8);
  ASSERT_EQ(n, 3);
  EXPECT_EQ(r[0].n_px, 10 * 36);
  EXPECT_EQ(r[0].min_u, 10);
  EXPECT_EQ(r[0].max_u, 19);
  EXPECT_EQ(r[0].min_v, 5);
  EXPECT_EQ(r[0].max_v, 40);
  EXPECT_EQ(r[0].cog_u_q4, 232);  // 14.5 px
  EXPECT_EQ(r[0].cog_v_q4, 360);  // 22.5 px
  EXPECT_EQ(r[0].disparity_q8, 320 * 16);
  EXPECT_EQ(r[1].disparity_q8, 192 * 16);
  EXPECT_EQ(r[2].n_px, 13 * 36);
  EXPECT_EQ(r[2].disparity_q8, (16 * (10 * 320 + 3 * 328) + 6) / 13);  // finer than 1/16 px
  EXPECT_EQ(lab->overflow_px(), 0u);
}

TEST(TrackLabeling, UShapeMergesThroughLaterRow) {
  auto lab = std::make_unique<Labeler>();
  LabelParams p;
  p.min_fragment_px = 1;
  ASSERT_TRUE(lab->init(16, 16, p));
  Disp d(16, 16);
  d.rect(2, 2, 3, 10, 100);
  d.rect(8, 2, 9, 10, 100);
  d.rect(2, 11, 9, 12, 100);  // joins both arms at the bottom
  Region r[4];
  ASSERT_EQ(lab->label(d.view(), r, 4), 1);
  EXPECT_EQ(r[0].n_px, 2 * 9 * 2 + 8 * 2);
  EXPECT_EQ(lab->provisional_labels(), 2);
}

// The worst case the table is sized for: one isolated pixel in every 2x2 cell, full frame.
TEST(TrackLabeling, DotsPatternFillsTableExactlyWithoutOverflow) {
  auto lab = std::make_unique<Labeler>();
  LabelParams p;
  p.min_fragment_px = 1;
  const int w = hc::cap::kMaxWidth, h = hc::cap::kMaxHeight;
  ASSERT_TRUE(lab->init(w, h, p));
  Disp d(w, h);
  for (int y = 0; y < h; y += 2)
    for (int x = 0; x < w; x += 2) d.px[static_cast<std::size_t>(y) * w + x] = 100;
  std::vector<Region> r(hc::cap::kMaxRegions);
  const int n = lab->label(d.view(), r.data(), hc::cap::kMaxRegions);
  EXPECT_EQ(lab->provisional_labels(), kMaxProvisionalLabels);
  EXPECT_EQ(lab->overflow_px(), 0u);
  EXPECT_EQ(n, hc::cap::kMaxRegions);  // output capacity reached; the rest counted
  EXPECT_EQ(lab->dropped_regions(), static_cast<std::uint32_t>(kMaxProvisionalLabels - hc::cap::kMaxRegions));
}

// A full-frame chessboard of two disparities far apart: under 8-connectivity the two colours are
// two diagonal lattices, each one region.
TEST(TrackLabeling, ChessboardOfTwoDepthsIsTwoRegions) {
  auto lab = std::make_unique<Labeler>();
  LabelParams p;
  p.min_fragment_px = 1;
  const int w = hc::cap::kMaxWidth, h = hc::cap::kMaxHeight;
  ASSERT_TRUE(lab->init(w, h, p));
  Disp d(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.px[static_cast<std::size_t>(y) * w + x] = ((x + y) & 1) ? 100 : 400;
  std::vector<Region> r(hc::cap::kMaxRegions);
  ASSERT_EQ(lab->label(d.view(), r.data(), hc::cap::kMaxRegions), 2);
  EXPECT_EQ(r[0].n_px + r[1].n_px, w * h);
  EXPECT_EQ(lab->overflow_px(), 0u);
}

// Beyond the sized worst case: disparities 100 + 300 * ((x + 2y) mod 4) differ from all four
// visited neighbours by more than the step, so every pixel would need its own label. The overflow
// is counted, nothing breaks, and a real person labeled before the table filled is still found.
TEST(TrackLabeling, AdversarialDisparityPatternOverflowsTableAndIsCounted) {
  auto lab = std::make_unique<Labeler>();
  LabelParams p;
  p.min_fragment_px = 50;
  const int w = hc::cap::kMaxWidth, h = hc::cap::kMaxHeight;
  ASSERT_TRUE(lab->init(w, h, p));
  Disp d(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.px[static_cast<std::size_t>(y) * w + x] = static_cast<std::uint16_t>(100 + 300 * ((x + 2 * y) % 4));
  d.rect(0, 0, w - 1, 19, 640);  // a solid block in the first rows: labeled before the table fills
  std::vector<Region> r(hc::cap::kMaxRegions);
  const int n = lab->label(d.view(), r.data(), hc::cap::kMaxRegions);
  EXPECT_EQ(lab->provisional_labels(), kMaxProvisionalLabels);
  EXPECT_GT(lab->overflow_px(), 0u);
  EXPECT_EQ(lab->overflow_px(), static_cast<std::uint32_t>(w * (h - 20) - (kMaxProvisionalLabels - 1)));
  ASSERT_EQ(n, 1);
  EXPECT_EQ(r[0].n_px, w * 20);
  // The next frame starts clean.
  Disp empty(w, h);
  EXPECT_EQ(lab->label(empty.view(), r.data(), hc::cap::kMaxRegions), 0);
  EXPECT_EQ(lab->overflow_px(), 0u);
}

TEST(TrackLabeling, FullRegionTableKeepsTheLargest) {
  auto lab = std::make_unique<Labeler>();
  LabelParams p;
  p.min_fragment_px = 1;
  ASSERT_TRUE(lab->init(64, 8, p));
  Disp d(64, 8);
  d.rect(0, 0, 0, 0, 100);    // 1 px
  d.rect(4, 0, 6, 0, 100);    // 3 px
  d.rect(10, 0, 11, 0, 100);  // 2 px
  d.rect(20, 0, 29, 0, 100);  // 10 px
  Region r[2];
  ASSERT_EQ(lab->label(d.view(), r, 2), 2);
  EXPECT_EQ(lab->dropped_regions(), 2u);
  const int a = std::max(r[0].n_px, r[1].n_px), b = std::min(r[0].n_px, r[1].n_px);
  EXPECT_EQ(a, 10);
  EXPECT_EQ(b, 3);
}

TEST(TrackMeasure, Eqs2And3InIntegerMillimetres) {
  const double b = 120, f = 400.5, cx = 319.5, cy = 239.5;
  const StereoGeometry g = StereoGeometry::make(b, f, cx, cy);
  for (int d_q4 : {16 * 4, 16 * 9 + 3, 16 * 20, 16 * 60 + 15}) {
    for (int u_q4 : {0, 16 * 100 + 7, 16 * 500}) {
      const int v_q4 = 16 * 400 + 5;
      std::int32_t x, y, z;
      ASSERT_TRUE(measure_point(g, u_q4, v_q4, d_q4, x, y, z));
      const double dd = d_q4 / 16.0, zz = b * f / dd;
      EXPECT_NEAR(z, zz, 0.5 + zz * 1e-4);
      EXPECT_NEAR(x, zz / f * (u_q4 / 16.0 - cx), 1.0);
      EXPECT_NEAR(y, zz / f * (v_q4 / 16.0 - cy), 1.0);
    }
  }
  std::int32_t x, y, z;
  EXPECT_FALSE(measure_point(g, 0, 0, 0, x, y, z));
  EXPECT_NEAR(pixels_to_mm(g, 100, 16 * 10), 100 * 120 / 10, 1);
}

TEST(TrackMeasure, SizeFiltersRejectNonPeople) {
  const StereoGeometry g = StereoGeometry::make(120, 400, 320, 240);
  LabelParams p;  // person: height 600..2300 mm, width 150..1500 mm
  Region person, bird, cart;
  // d = 16 px -> z = 3000 mm, 1 px = 7.5 mm
  person.disparity_q8 = bird.disparity_q8 = cart.disparity_q8 = 16 * 256;
  person.min_u = 100, person.max_u = 159, person.min_v = 50, person.max_v = 279;  // 450 x 1725 mm
  bird.min_u = 10, bird.max_u = 19, bird.min_v = 10, bird.max_v = 15;             // 75 x 45 mm
  cart.min_u = 200, cart.max_u = 499, cart.min_v = 300, cart.max_v = 399;         // 2250 x 750 mm
  person.n_px = bird.n_px = cart.n_px = 500;
  Region all[] = {bird, person, cart};
  Measurement m[4];
  std::uint32_t dropped = 0;
  ASSERT_EQ(measure_regions(g, p, all, 3, m, 4, &dropped), 1);
  EXPECT_NEAR(m[0].height_mm, 1725, 1);
  EXPECT_NEAR(m[0].width_mm, 450, 1);
  EXPECT_EQ(m[0].z_mm, 3000);
  Region far = person;
  far.min_u = 300, far.max_u = 359;  // beside the first, columns apart: not merged
  Region two[] = {person, far};
  EXPECT_EQ(measure_regions(g, p, two, 2, m, 1, &dropped), 1);
  EXPECT_EQ(dropped, 1u);
}

// A 1.0 m child 9.8 m away, seen from 7.5 m up at 40 deg (the simulator's strong_shadows scene): its
// box is 6 x 21 px at d = 3.06 px = 235 x 823 mm, foreshortened by the tilt. The default size window
// keeps it (the old 900 / 250 mm lower bounds dropped it, and its crossing went uncounted); a strip
// of floor shadow and a bag stay out.
TEST(TrackMeasure, SmallPeopleAreCandidatesShadowStripsAreNot) {
  const StereoGeometry g = StereoGeometry::make(120, 256.75, 159.5, 119.5);
  LabelParams p;
  Region child, strip, bag;
  child.disparity_q8 = strip.disparity_q8 = bag.disparity_q8 = 49 * 16;  // 3.06 px, z = 10.06 m, 1 px = 39 mm
  child.min_u = 149, child.max_u = 154, child.min_v = 132, child.max_v = 152;  // 235 x 823 mm
  strip.min_u = 100, strip.max_u = 129, strip.min_v = 200, strip.max_v = 202;  // 1176 x 118 mm
  bag.min_u = 200, bag.max_u = 202, bag.min_v = 150, bag.max_v = 158;          // 118 x 353 mm
  child.n_px = strip.n_px = bag.n_px = 87;
  child.cog_u_q4 = 151 * 16, child.cog_v_q4 = 142 * 16;
  strip.cog_u_q4 = 115 * 16, strip.cog_v_q4 = 201 * 16;
  bag.cog_u_q4 = 201 * 16, bag.cog_v_q4 = 154 * 16;
  Region all[] = {strip, child, bag};
  Measurement m[4];
  ASSERT_EQ(measure_regions(g, p, all, 3, m, 4, nullptr), 1);
  EXPECT_NEAR(m[0].height_mm, 823, 15);
  EXPECT_NEAR(m[0].width_mm, 235, 10);
  LabelParams old = p;
  old.min_height_mm = 900, old.min_width_mm = 250;
  Region again[] = {child};
  EXPECT_EQ(measure_regions(g, old, again, 1, m, 4, nullptr), 0);
}

// A person near the camera whose legs are below the image (the bottom rows the matcher can reach
// end at height - 1 - block_radius): only head and shoulders, 500 mm of height, are in view. Held to
// min_height_mm (600) they are not a candidate; a region whose box reaches the border rows is held
// to cut_min_height_mm instead. The same 500 mm region in mid-image stays out (a bag, a low shadow).
TEST(TrackMeasure, APersonCutByTheBottomBorderIsHeldToTheCutHeight) {
  const StereoGeometry g = StereoGeometry::make(120, 400, 320, 240);
  LabelParams p;
  p.cut_min_height_mm = 450;
  p.image_height = 480;
  p.border_rows = 5;
  Region cut, mid;
  cut.disparity_q8 = mid.disparity_q8 = 16 * 256;  // z = 3000 mm, 1 px = 7.5 mm
  cut.min_u = 100, cut.max_u = 159, cut.min_v = 408, cut.max_v = 474;  // 450 x 502 mm, to row 474
  mid = cut;
  mid.min_v = 200, mid.max_v = 266;
  cut.n_px = mid.n_px = 2000;
  cut.cog_u_q4 = mid.cog_u_q4 = 130 * 16;
  cut.cog_v_q4 = 440 * 16, mid.cog_v_q4 = 233 * 16;
  Measurement m[2];
  Region a[] = {cut};
  ASSERT_EQ(measure_regions(g, p, a, 1, m, 2, nullptr), 1) << "cut by the border: held to 450 mm";
  EXPECT_NEAR(m[0].height_mm, 502, 2);
  Region b[] = {mid};
  EXPECT_EQ(measure_regions(g, p, b, 1, m, 2, nullptr), 0) << "in mid-image: held to 600 mm";
  LabelParams unknown = p;
  unknown.image_height = 0;
  Region c[] = {cut};
  EXPECT_EQ(measure_regions(g, unknown, c, 1, m, 2, nullptr), 0) << "image height unknown: never cut";
  Region top = mid;
  top.min_v = 5, top.max_v = 71;
  top.cog_v_q4 = 38 * 16;
  Region d[] = {top};
  EXPECT_EQ(measure_regions(g, p, d, 1, m, 2, nullptr), 1) << "the top border cuts too";
}

// The labeler against a plain flood fill (8-neighbours join when both have a disparity within
// disparity_step_q4 of each other; regions in the order of their first pixel) on speckled images of
// odd sizes: the row-flag scan (labeling.cpp) must give the same regions as the definition.
TEST(TrackLabeling, SpeckledImagesMatchFloodFill) {
  std::uint32_t rng = 12345;
  const auto next = [&rng]() {
    rng = rng * 1664525u + 1013904223u;
    return rng >> 8;
  };
  const int sizes[][2] = {{37, 23}, {70, 41}, {16, 5}, {1, 9}, {9, 1}};
  for (const auto& sz : sizes)
    for (int density = 30; density <= 90; density += 30)
      for (int spread = 0; spread <= 40; spread += 20) {
        const int w = sz[0], h = sz[1];
        Disp d(w, h);
        for (auto& v : d.px)
          v = static_cast<std::uint16_t>(static_cast<int>(next() % 100) < density ? 100 + static_cast<int>(next() % (spread + 1)) : 0);
        LabelParams p;
        p.min_fragment_px = 2;
        auto lab = std::make_unique<Labeler>();
        ASSERT_TRUE(lab->init(w, h, p));
        Region r[hc::cap::kMaxRegions];
        const int n = lab->label(d.view(), r, hc::cap::kMaxRegions);
        // Reference.
        std::vector<int> comp(d.px.size(), -1);
        std::vector<Region> ref;
        std::vector<std::int64_t> su, sv, sd;
        for (int y0 = 0; y0 < h; ++y0)
          for (int x0 = 0; x0 < w; ++x0) {
            const std::size_t i0 = static_cast<std::size_t>(y0) * w + x0;
            if (d.px[i0] == 0 || comp[i0] >= 0) continue;
            const int c = static_cast<int>(su.size());
            std::vector<std::size_t> stack{i0};
            comp[i0] = c;
            Region g;
            g.min_u = static_cast<std::int16_t>(w), g.min_v = static_cast<std::int16_t>(h), g.max_u = g.max_v = -1;
            std::int64_t a = 0, b = 0, e = 0;
            while (!stack.empty()) {
              const std::size_t i = stack.back();
              stack.pop_back();
              const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
              ++g.n_px, a += x, b += y, e += d.px[i];
              g.min_u = std::min<std::int16_t>(g.min_u, static_cast<std::int16_t>(x));
              g.max_u = std::max<std::int16_t>(g.max_u, static_cast<std::int16_t>(x));
              g.min_v = std::min<std::int16_t>(g.min_v, static_cast<std::int16_t>(y));
              g.max_v = std::max<std::int16_t>(g.max_v, static_cast<std::int16_t>(y));
              for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                  const int xx = x + dx, yy = y + dy;
                  if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
                  const std::size_t j = static_cast<std::size_t>(yy) * w + xx;
                  if (d.px[j] == 0 || comp[j] >= 0 || std::abs(d.px[j] - d.px[i]) > p.disparity_step_q4) continue;
                  comp[j] = c;
                  stack.push_back(j);
                }
            }
            ref.push_back(g);
            su.push_back(a), sv.push_back(b), sd.push_back(e);
          }
        std::vector<int> keep;
        for (int c = 0; c < static_cast<int>(ref.size()); ++c)
          if (ref[c].n_px >= p.min_fragment_px) keep.push_back(c);
        ASSERT_LE(static_cast<int>(keep.size()), hc::cap::kMaxRegions);
        ASSERT_EQ(n, static_cast<int>(keep.size())) << w << "x" << h << " density " << density << " spread " << spread;
        for (int k = 0; k < n; ++k) {
          const Region& g = ref[keep[k]];
          const std::int64_t np = g.n_px;
          EXPECT_EQ(r[k].n_px, g.n_px);
          EXPECT_EQ(r[k].min_u, g.min_u);
          EXPECT_EQ(r[k].max_u, g.max_u);
          EXPECT_EQ(r[k].min_v, g.min_v);
          EXPECT_EQ(r[k].max_v, g.max_v);
          EXPECT_EQ(r[k].cog_u_q4, (su[keep[k]] * 16 + np / 2) / np);
          EXPECT_EQ(r[k].cog_v_q4, (sv[keep[k]] * 16 + np / 2) / np);
          EXPECT_EQ(r[k].disparity_q8, (sd[keep[k]] * 16 + np / 2) / np);
        }
        EXPECT_EQ(lab->overflow_px(), 0u);
      }
}

// Holes in the disparity split a person into head, torso and legs at nearly the same depth: one
// candidate. Two people one behind the other (different z) stay two.
TEST(TrackMeasure, FragmentsOfOnePersonMerge) {
  const StereoGeometry g = StereoGeometry::make(120, 400, 320, 240);
  LabelParams p;
  p.min_region_px = 100;
  Region head, legs, behind;
  head.disparity_q8 = 16 * 256;
  legs.disparity_q8 = 16 * 256 + 64;
  head.min_u = 120, head.max_u = 140, head.min_v = 50, head.max_v = 149;
  legs.min_u = 110, legs.max_u = 150, legs.min_v = 160, legs.max_v = 279;
  head.cog_u_q4 = 130 * 16, head.cog_v_q4 = 100 * 16, head.n_px = 60;
  legs.cog_u_q4 = 130 * 16, legs.cog_v_q4 = 220 * 16, legs.n_px = 90;
  behind = legs;
  behind.disparity_q8 = 10 * 256;  // 4.8 m
  behind.n_px = 400;
  Region r[] = {head, legs, behind};
  Measurement m[4];
  ASSERT_EQ(measure_regions(g, p, r, 3, m, 4, nullptr), 2);
  EXPECT_EQ(m[0].n_px, 150);  // head + legs: each alone is below min_region_px
  EXPECT_NEAR(m[0].height_mm, 230 * 7.5, 20);  // at the merged mean disparity
  EXPECT_EQ(m[1].n_px, 400);
}

}  // namespace
}  // namespace hc::fw
