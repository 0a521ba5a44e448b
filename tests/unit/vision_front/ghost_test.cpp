// tests/unit/vision_front/ghost_test.cpp — revealed-surface regions (a learned shadow gone): the test, the places, absorb.
#include <gtest/gtest.h>

#include <algorithm>

#include "firmware/background.hpp"
#include "firmware/bg_depth.hpp"
#include "firmware/ghost.hpp"
#include "front_util.hpp"

namespace hc::fw {
namespace {

using hc::test::Img;
constexpr int kW = 64, kH = 48;

// A floor with a learned background (colour texture) at disparity 40/16 px; a patch of the frame is
// `gain` times the background with the colour scaled per channel by `tint` (1 = same chromaticity),
// at disparity `d_q4`.
struct Scene {
  Img<std::uint8_t> bg{kW, kH, 3}, frame{kW, kH, 3};
  Img<std::uint16_t> disp{kW, kH, 1, 0}, bg_disp{kW, kH, 1, 40};
  Region r;
  Scene(double gain, const double tint[3], int d_q4) {
    hc::test::Texture tex(3);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c) {
          const int v = 40 + tex.sample(x + 100 * c, y) / 3;
          bg.at(x, y, c) = static_cast<std::uint8_t>(v);
          frame.at(x, y, c) = static_cast<std::uint8_t>(v);
        }
    for (int y = 20; y < 30; ++y)
      for (int x = 20; x < 34; ++x) {
        for (int c = 0; c < 3; ++c)
          frame.at(x, y, c) = static_cast<std::uint8_t>(std::min(255.0, bg.at(x, y, c) * gain * tint[c]));
        disp.at(x, y) = static_cast<std::uint16_t>(d_q4);
      }
    r.n_px = 140;
    r.min_u = 20, r.max_u = 33, r.min_v = 20, r.max_v = 29;
    r.cog_u_q4 = 27 * 16, r.cog_v_q4 = 25 * 16;
    r.disparity_q8 = d_q4 * 16;
  }
  bool test(const GhostParams& p = {}) const {
    return is_revealed_surface(frame.cview(), bg.cview(), disp.cview(), bg_disp.cview(), r, p);
  }
};

constexpr double kSame[3] = {1, 1, 1};

TEST(FrontGhost, TheFloorLitAgainAtItsOwnDepthIsASurface) {
  EXPECT_TRUE(Scene(1.6, kSame, 41).test()) << "a shadow of 1/1.6 gone, disparity 1/40 above the floor's";
}

TEST(FrontGhost, SomethingInFrontOfTheSurfaceIsNot) {
  EXPECT_FALSE(Scene(1.6, kSame, 48).test()) << "20 % nearer than the floor: stands in front of it";
  EXPECT_TRUE(Scene(1.6, kSame, 46).test()) << "15 % (the matcher's own bias on a ghost can be 11 %)";
}

TEST(FrontGhost, DarkerOrMuchBrighterOrAnotherColourIsNot) {
  EXPECT_FALSE(Scene(0.6, kSame, 40).test()) << "darker: a shadow or a person, not a shadow gone";
  EXPECT_FALSE(Scene(1.02, kSame, 40).test()) << "hardly brighter: noise";
  const double red[3] = {1.5, 0.8, 0.8};
  EXPECT_FALSE(Scene(1.5, red, 40).test()) << "brighter but of another colour: something there";
  GhostParams cone;
  cone.max_gain_q8 = 384;  // a cone of 1.5x
  EXPECT_FALSE(Scene(1.6, kSame, 40).test(cone)) << "brighter than the shadow cone allows";
}

TEST(FrontGhost, DisabledOrWithoutBackgroundDepthNothingIsAGhost) {
  Scene s(1.6, kSame, 40);
  GhostParams off;
  off.enabled = false;
  EXPECT_FALSE(s.test(off));
  for (auto& v : s.bg_disp.px) v = 0;  // no background disparity known
  EXPECT_FALSE(s.test());
}

TEST(FrontGhost, APlaceIsAGhostOnlyAfterFramesThereAndAMovingOneNever) {
  Region r;
  r.cog_u_q4 = 100 * 16, r.cog_v_q4 = 50 * 16;
  GhostPlaces still;
  for (int f = 1; f <= 8; ++f) {
    still.begin_frame();
    EXPECT_EQ(still.confirm(r, 8), f == 8) << "frame " << f;
    still.end_frame();
  }
  still.clear();  // a relearned background: the count starts again
  still.begin_frame();
  EXPECT_FALSE(still.confirm(r, 8));
  still.end_frame();
  // Walking 3 px a frame: never at one place for long.
  GhostPlaces walking;
  for (int f = 0; f < 30; ++f) {
    walking.begin_frame();
    r.cog_u_q4 = (100 + 3 * f) * 16;
    EXPECT_FALSE(walking.confirm(r, 8)) << "frame " << f;
    walking.end_frame();
  }
  // Gaps of up to kGhostMaxMisses frames keep the count; a longer one forgets the place.
  GhostPlaces gaps;
  r.cog_u_q4 = 100 * 16;
  int passes = 0;
  bool confirmed = false;
  for (int f = 0; f < 40 && !confirmed; ++f) {
    gaps.begin_frame();
    if (f % (kGhostMaxMisses + 1) == 0) {
      ++passes;
      confirmed = gaps.confirm(r, 4);
    }
    gaps.end_frame();
  }
  EXPECT_TRUE(confirmed);
  EXPECT_EQ(passes, 4);
  GhostPlaces forgets;
  for (int f = 0; f < 40; ++f) {
    forgets.begin_frame();
    if (f % (kGhostMaxMisses + 2) == 0) {
      EXPECT_FALSE(forgets.confirm(r, 2)) << "frame " << f;
    }
    forgets.end_frame();
  }
}

TEST(FrontGhost, AbsorbTakesTheBoxsForegroundIntoTheBackgroundAtOnce) {
  BackgroundModel bm;
  BackgroundParams p;
  p.learn_frames = 4;
  ASSERT_TRUE(bm.init(kW, kH, 3, p));
  Scene s(1.6, kSame, 40);
  Img<std::uint8_t> mask(kW, kH);
  for (int i = 0; i < p.learn_frames; ++i) bm.apply(s.bg.cview(), mask.view());
  ASSERT_FALSE(bm.learning());
  auto fg_in_patch = [&] {
    int n = 0;
    for (int y = 20; y < 30; ++y)
      for (int x = 20; x < 34; ++x) n += mask.at(x, y) != 0;
    return n;
  };
  bm.apply(s.frame.cview(), mask.view());
  ASSERT_GT(fg_in_patch(), 14 * 10 * 9 / 10) << "the lit patch is foreground";
  EXPECT_EQ(bm.absorb(s.frame.cview(), mask.cview(), 20, 20, 33, 29), static_cast<std::uint32_t>(fg_in_patch()));
  bm.apply(s.frame.cview(), mask.view());
  EXPECT_EQ(fg_in_patch(), 0) << "background from the next frame on";
}

// The vacated-place test switched on, at the setting measured (it is off by default).
GhostParams on() {
  GhostParams p;
  p.vacated_max_kept_pct = kVacatedMaxKeptPctOn;
  return p;
}

// A vacated place (ghost.hpp): the background learned a person at 5 px over x 10..39, y 4..43 in
// front of a wall at 4 px. The depth test's record of this frame: `behind_pct` % of those pixels lay
// on the wall (dropped, behind the learned person), the rest on the learned person's own depth
// (dropped), except a block [x0, x1) x [y0, y1) that survived at 5.25 px: the region judged.
struct Vacated {
  Img<std::uint16_t> disp{kW, kH, 1, 0}, bg_disp{kW, kH, 1, 64};
  Img<std::uint8_t> mark{kW, kH, 1, kDepthKept};
  Region r;
  Vacated(int behind_pct, int x0, int x1, int y0, int y1) {
    int i = 0;
    for (int y = 4; y < 44; ++y)
      for (int x = 10; x < 40; ++x, ++i) {
        bg_disp.at(x, y) = 80;
        mark.at(x, y) = (i * 7 % 100) < behind_pct ? kDepthBehind : kDepthOnSurface;
      }
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        disp.at(x, y) = 84;
        mark.at(x, y) = kDepthKept;
      }
    r.n_px = (x1 - x0) * (y1 - y0);
    r.min_u = static_cast<std::int16_t>(x0), r.max_u = static_cast<std::int16_t>(x1 - 1);
    r.min_v = static_cast<std::int16_t>(y0), r.max_v = static_cast<std::int16_t>(y1 - 1);
    r.cog_u_q4 = (x0 + x1 - 1) * 8, r.cog_v_q4 = (y0 + y1 - 1) * 8;
    r.disparity_q8 = 84 * 16;
  }
  // The window: at least 30 x 40 px (a person's size at this depth, as the pipeline passes it).
  bool test(const GhostParams& p = on(), int min_w = 30, int min_h = 40) const {
    return is_vacated_place(disp.cview(), bg_disp.cview(), mark.cview(), r, min_w, min_h, p);
  }
};

TEST(FrontGhost, AVacatedPlaceIsJudgedOverAPersonsSizeAroundWhatIsLeft) {
  const Vacated v(40, 22, 28, 20, 30);
  EXPECT_TRUE(v.test()) << "a 6 x 10 remnant in a 30 x 40 window of dropped pixels, 40 % of them behind";
  EXPECT_FALSE(v.test(on(), 0, 0)) << "the remnant's own box is all kept: nothing to judge it by";
  EXPECT_FALSE(v.test(GhostParams{})) << "off by default";
  GhostParams disabled = on();
  disabled.enabled = false;
  EXPECT_FALSE(v.test(disabled));
}

TEST(FrontGhost, APersonKeepsTheirDisparitiesAndAShadowLiesOnTheSurfaceNotBehind) {
  EXPECT_FALSE(Vacated(40, 12, 38, 8, 42).test()) << "most of the window kept: a person (their edges dropped, some behind)";
  EXPECT_FALSE(Vacated(5, 22, 28, 20, 30).test()) << "dropped, but hardly any behind: on the surface (a shadow)";
  EXPECT_TRUE(Vacated(15, 22, 28, 20, 30).test()) << "15 % behind is enough";
  GhostParams strict = on();
  strict.vacated_min_behind_pct = 20;
  EXPECT_FALSE(Vacated(15, 22, 28, 20, 30).test(strict));
}

TEST(FrontGhost, AnAnchoredPlaceDoesNotFollowASlowWalker) {
  // Someone far away walking slowly: 0.5 px a frame, under kGhostMovePx. A following place keeps up
  // with them (the lit-shadow test relies on its other conditions); an anchored one (the vacated
  // places' table) loses them once they are kGhostMovePx from where it first saw them.
  Region r;
  r.cog_v_q4 = 40 * 16;
  GhostPlaces follows, anchored(false);
  bool followed = false, anchored_confirmed = false;
  for (int f = 0; f < 8; ++f) {
    r.cog_u_q4 = 200 * 16 + f * 8;
    follows.begin_frame();
    anchored.begin_frame();
    followed = follows.confirm(r, 8);
    anchored_confirmed = anchored_confirmed || anchored.confirm(r, 8);
    follows.end_frame();
    anchored.end_frame();
  }
  EXPECT_TRUE(followed);
  EXPECT_FALSE(anchored_confirmed);
  // Standing still, or jittering within kGhostMovePx of where it was first seen, it confirms.
  GhostPlaces still(false);
  bool confirmed = false;
  for (int f = 0; f < 8; ++f) {
    r.cog_u_q4 = 200 * 16 + (f % 2 ? 16 : -16);  // first seen at -1 px, then +1, -1, ...
    still.begin_frame();
    confirmed = still.confirm(r, 8);
    still.end_frame();
  }
  EXPECT_TRUE(confirmed);
}

TEST(FrontGhost, AVacatedPlaceIsNotJudgedFarAway) {
  Vacated v(40, 22, 28, 20, 30);
  GhostParams p = on();
  EXPECT_EQ(p.vacated_min_disparity_q4, 64);
  EXPECT_TRUE(v.test(p)) << "the remnant at 5.25 px";
  p.vacated_min_disparity_q4 = 85;  // 5.3 px
  EXPECT_FALSE(v.test(p)) << "beyond the range: a far person standing or walking slowly looks the same";
}

TEST(FrontGhost, AVacatedPlaceNeedsEnoughJudgedPixels) {
  Vacated v(40, 22, 35, 20, 30);
  for (int y = 4; y < 44; ++y)
    for (int x = 10; x < 40; ++x)
      if (v.disp.at(x, y) == 0) v.mark.at(x, y) = kDepthKept;  // nothing dropped: only the remnant had a disparity
  for (int x = 22; x < 35; ++x) v.mark.at(x, 21) = kDepthBehind, v.disp.at(x, 21) = 0;
  EXPECT_FALSE(v.test()) << "what little had a disparity is mostly kept (a person with a row of mismatches)";
  Img<std::uint16_t> none(kW, kH, 1, 0);
  Img<std::uint8_t> behind(kW, kH, 1, kDepthKept);
  for (int x = 22; x < 28; ++x) behind.at(x, 21) = kDepthBehind;
  EXPECT_FALSE(is_vacated_place(none.cview(), v.bg_disp.cview(), behind.cview(), v.r, 30, 40, on()))
      << "only a few pixels, all behind: fewer than kVacatedMinSamples judged decide nothing";
}

}  // namespace
}  // namespace hc::fw
