// tests/unit/vision_front/stereo_test.cpp — subtraction stereo: exact, sub-pixel, masked, LR check, worst cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "firmware/shadow.hpp"
#include "firmware/stereo.hpp"
#include "unit/vision_front/front_util.hpp"

namespace {

using hc::test::Img;
using hc::test::Texture;
using namespace hc::fw;

// Left = texture; right(x) = left(x + shift) so left pixel x matches right x - shift.
void make_pair(const Texture& t, int w, int h, double shift, Img<std::uint8_t>& l, Img<std::uint8_t>& r) {
  l = Img<std::uint8_t>(w, h);
  r = Img<std::uint8_t>(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      l.at(x, y) = t.sample(x, y);
      r.at(x, y) = t.sample(x + shift, y);
    }
}

StereoParams params(int max_d) {
  StereoParams p;
  p.max_disparity = max_d;
  return p;
}

TEST(FrontStereo, FullFrameIntegerShiftIsExact) {
  Texture t(1);
  Img<std::uint8_t> l, r;
  make_pair(t, 160, 120, 7.0, l, r);
  StereoMatcher m;
  ASSERT_TRUE(m.init(160, 120, params(32)));
  Img<std::uint16_t> d(160, 120, 1, 0xABCD);
  m.compute(l.cview(), r.cview(), {}, {}, d.view());
  int n = 0, exact = 0, close = 0;
  for (int y = 10; y < 110; ++y)
    for (int x = 50; x < 150; ++x) {
      ++n;
      exact += d.at(x, y) == 7 * 16;
      close += std::abs(static_cast<int>(d.at(x, y)) - 7 * 16) <= 2;
    }
  EXPECT_GT(exact, n * 7 / 10) << "integer shift: most pixels give exactly 7 px x 16";
  EXPECT_GT(close, n * 97 / 100);
}

TEST(FrontStereo, SubPixelFractionalShift) {
  Texture t(2);
  Img<std::uint8_t> l, r;
  make_pair(t, 160, 120, 9.5, l, r);
  StereoMatcher m;
  ASSERT_TRUE(m.init(160, 120, params(32)));
  Img<std::uint16_t> d(160, 120);
  m.compute(l.cview(), r.cview(), {}, {}, d.view());
  double err = 0;
  int n = 0, valid = 0;
  for (int y = 10; y < 110; ++y)
    for (int x = 50; x < 150; ++x) {
      ++n;
      if (d.at(x, y) == 0) continue;
      ++valid;
      err += std::abs(d.at(x, y) / 16.0 - 9.5);
    }
  ASSERT_GT(valid, n * 8 / 10);
  EXPECT_LT(err / valid, 0.2) << "mean sub-pixel error, px";
}

TEST(FrontStereo, MaskedMatchesOnlyForegroundAndZeroElsewhere) {
  // Background at disparity 3; a foreground block at disparity 11 in x 60..99, y 30..79 of the left.
  const int w = 160, h = 120, dfg = 11, dbg = 3;
  Texture tb(3), tf(4);
  Img<std::uint8_t> l(w, h), r(w, h), ml(w, h), mr(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool in_l = x >= 60 && x < 100 && y >= 30 && y < 80;
      const bool in_r = x >= 60 - dfg && x < 100 - dfg && y >= 30 && y < 80;
      l.at(x, y) = in_l ? tf.sample(x, y) : tb.sample(x, y);
      r.at(x, y) = in_r ? tf.sample(x + dfg, y) : tb.sample(x + dbg, y);
      ml.at(x, y) = in_l ? kLabelForeground : kLabelBackground;
      mr.at(x, y) = in_r ? kLabelForeground : kLabelBackground;
    }
  ml.at(10, 10) = kLabelShadow;  // a shadow pixel is not matched
  StereoMatcher m;
  ASSERT_TRUE(m.init(w, h, params(32)));
  Img<std::uint16_t> d(w, h, 1, 0x7777);
  m.compute(l.cview(), r.cview(), ml.cview(), mr.cview(), d.view());
  int inside = 0, exact = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (ml.at(x, y) != kLabelForeground) {
        ASSERT_EQ(d.at(x, y), 0) << "outside the mask at " << x << "," << y;
        continue;
      }
      ++inside;
      exact += std::abs(static_cast<int>(d.at(x, y)) - dfg * 16) <= 1;
    }
  EXPECT_GT(exact, inside * 85 / 100) << "foreground block disparity";
}

TEST(FrontStereo, LeftRightCheckRejectsOcclusions) {
  // Full frame: near block (disparity 14) over background (disparity 2). In the left image the
  // background strip just left of the block is hidden in the right image.
  const int w = 200, h = 100, dn = 14, db = 2;
  Texture tb(5), tn(6);
  Img<std::uint8_t> l(w, h), r(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      l.at(x, y) = (x >= 100 && x < 150) ? tn.sample(x, y) : tb.sample(x, y);
      r.at(x, y) = (x >= 100 - dn && x < 150 - dn) ? tn.sample(x + dn, y) : tb.sample(x + db, y);
    }
  auto wrong_in_occlusion = [&](int lr_tol) {
    StereoMatcher m;
    StereoParams p = params(32);
    p.lr_tolerance_px = lr_tol;
    EXPECT_TRUE(m.init(w, h, p));
    Img<std::uint16_t> d(w, h);
    m.compute(l.cview(), r.cview(), {}, {}, d.view());
    int wrong = 0;
    // Occluded: left x with x - db in [100 - dn, 150 - dn) of the right, i.e. x in [100-dn+db, 100).
    for (int y = 10; y < 90; ++y)
      for (int x = 100 - dn + db + 1; x < 100 - 3; ++x)
        wrong += d.at(x, y) != 0 && std::abs(d.at(x, y) - db * 16) > 16;
    return wrong;
  };
  const int with_check = wrong_in_occlusion(1);
  const int without = wrong_in_occlusion(1000);
  EXPECT_GT(without, 100) << "the scene must produce occlusion errors without the check";
  EXPECT_LT(with_check, without / 4);
}

TEST(FrontStereo, WorstCasesDoNotCrashAndStayInRange) {
  const int w = 320, h = 240;
  StereoMatcher m;
  ASSERT_TRUE(m.init(w, h, params(64)));
  Img<std::uint8_t> l(w, h), r(w, h), chess(w, h), all(w, h, 1, kLabelForeground);
  Texture t(7);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      l.at(x, y) = t.sample(x, y);
      r.at(x, y) = t.sample(x + 5, y);
      chess.at(x, y) = ((x + y) & 1) ? kLabelForeground : kLabelBackground;
    }
  Img<std::uint16_t> d(w, h);
  for (int pass = 0; pass < 3; ++pass) {
    const Img<std::uint8_t>& mk = pass == 0 ? chess : all;
    m.compute(l.cview(), r.cview(), mk.cview(), mk.cview(), d.view());
    for (std::uint16_t v : d.px) ASSERT_LT(v, 64 * 16);
  }
  Img<std::uint8_t> flat(w, h, 1, 128);
  m.compute(flat.cview(), flat.cview(), {}, {}, d.view());  // textureless: no crash, anything valid
  for (std::uint16_t v : d.px) ASSERT_LT(v, 64 * 16);
  // Wrong sizes are refused, the output zeroed.
  Img<std::uint8_t> small(16, 16);
  m.compute(small.cview(), small.cview(), {}, {}, d.view());
  for (std::uint16_t v : d.px) ASSERT_EQ(v, 0);
}

TEST(FrontStereo, AllForegroundMasksEqualFullFrame) {
  // The masked path (spans, right candidates) and the full-frame path give the same image when
  // every pixel is foreground.
  const int w = 200, h = 90;
  Texture t(8);
  Img<std::uint8_t> l, r;
  make_pair(t, w, h, 6.5, l, r);
  Img<std::uint8_t> all(w, h, 1, kLabelForeground);
  for (const int max_d : {24, 64}) {
    StereoMatcher m;
    ASSERT_TRUE(m.init(w, h, params(max_d)));
    Img<std::uint16_t> full(w, h), masked(w, h);
    m.compute(l.cview(), r.cview(), {}, {}, full.view());
    m.compute(l.cview(), r.cview(), all.cview(), all.cview(), masked.view());
    EXPECT_EQ(full.px, masked.px) << max_d << " disparities";
    int close = 0;
    for (int y = 10; y < h - 10; ++y)
      for (int x = 80; x < w - 10; ++x) close += std::abs(static_cast<int>(full.at(x, y)) - 104) <= 8;
    EXPECT_GT(close, (h - 20) * (w - 90) * 8 / 10) << max_d << " disparities";
  }
}

TEST(FrontStereo, OneRowMaskEqualsFullFrameRow) {
  // A row's disparities depend only on the rows its windows cover, not on which rows were matched
  // before it (column sums moved down from the row above must equal ones summed afresh). With
  // block radius 0 matching starts at row 0 (the old code slid row 0 from a row -1).
  const int w = 160, h = 60;
  Texture t(9);
  Img<std::uint8_t> l, r;
  make_pair(t, w, h, 5.0, l, r);
  for (const int radius : {0, 2, 5}) {
    StereoParams p = params(16);
    p.block_radius = radius;
    StereoMatcher m;
    ASSERT_TRUE(m.init(w, h, p));
    Img<std::uint16_t> full(w, h), one(w, h);
    m.compute(l.cview(), r.cview(), {}, {}, full.view());
    for (const int row : {radius, 30}) {
      Img<std::uint8_t> mask(w, h);
      for (int x = 0; x < w; ++x) mask.at(x, row) = kLabelForeground;
      m.compute(l.cview(), r.cview(), mask.cview(), {}, one.view());
      for (int x = 0; x < w; ++x) ASSERT_EQ(full.at(x, row), one.at(x, row)) << "r " << radius << " row " << row << " x " << x;
    }
  }
}

TEST(FrontStereo, InitRejectsBadParameters) {
  StereoMatcher m;
  EXPECT_FALSE(m.init(0, 10, params(16)));
  EXPECT_FALSE(m.init(100000, 10, params(16)));
  EXPECT_FALSE(m.init(100, 100, params(0)));
  EXPECT_FALSE(m.init(100, 100, params(100000)));
  StereoParams p = params(16);
  p.block_radius = 50;
  EXPECT_FALSE(m.init(100, 100, p));
  EXPECT_TRUE(m.init(100, 100, params(16)));
}

TEST(FrontStereo, ToGrayBt601) {
  Img<std::uint8_t> rgb(2, 1, 3), g(2, 1);
  rgb.at(0, 0, 0) = 255;
  rgb.at(1, 0, 0) = 255;
  rgb.at(1, 0, 1) = 255;
  rgb.at(1, 0, 2) = 255;
  to_gray(rgb.cview(), g.view());
  EXPECT_EQ(g.at(0, 0), 77);  // 0.299 x 255
  EXPECT_EQ(g.at(1, 0), 255);
}

}  // namespace
