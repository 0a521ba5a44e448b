// tests/unit/camera/decode_test.cpp — bb2 deinterleave + Bayer demosaic round trips, side-by-side YUYV/GREY split.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "decode/decode.hpp"

namespace hc::drivers::decode {
namespace {

using Bytes = std::vector<std::uint8_t>;

// A smooth RGB test image: each channel a sum of a linear ramp and (optionally) a sinusoid.
Bytes make_rgb(int w, int h, double amp, double wavelength_px, int seed) {
  Bytes img(static_cast<std::size_t>(w) * h * 3);
  const double k = 2 * M_PI / wavelength_px;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        double v = 80 + 0.1 * x * (c + 1) / 3.0 + 0.1 * y * (3 - c) / 3.0 + seed * 7;
        if (amp == 0) v += 50 * c;  // distinct channels, so a wrong pattern shows
        if (amp > 0) v += amp * std::sin(k * x + c + seed) * std::cos(k * 0.7 * y + 2 * c);
        img[(static_cast<std::size_t>(y) * w + x) * 3 + c] = static_cast<std::uint8_t>(std::lround(std::fmin(255, std::fmax(0, v))));
      }
    }
  }
  return img;
}

struct Err {
  int max_interior = 0;
  double mean = 0;
};

Err compare(const Bytes& a, const Bytes& b, int w, int h) {
  Err e;
  double sum = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w * 3; ++x) {
      const int d = std::abs(a[static_cast<std::size_t>(y) * w * 3 + x] - b[static_cast<std::size_t>(y) * w * 3 + x]);
      sum += d;
      if (y > 0 && y < h - 1 && x >= 3 && x < (w - 1) * 3 && d > e.max_interior) e.max_interior = d;
    }
  }
  e.mean = sum / (static_cast<double>(w) * h * 3);
  return e;
}

TEST(CamDecode, Bb2ByteZeroIsRightByteOneIsLeft) {
  const int w = 4, h = 2;
  Bytes raw(static_cast<std::size_t>(w) * h * 2);
  for (std::size_t i = 0; i < raw.size() / 2; ++i) {
    raw[2 * i] = static_cast<std::uint8_t>(0x10 + i);      // byte 0
    raw[2 * i + 1] = static_cast<std::uint8_t>(0xA0 + i);  // byte 1
  }
  Bytes l(static_cast<std::size_t>(w) * h), r(l.size());
  deinterleave_bb2(raw.data(), static_cast<std::size_t>(w) * 2, w, h, l.data(), w, r.data(), w);
  for (std::size_t i = 0; i < l.size(); ++i) {
    EXPECT_EQ(r[i], 0x10 + i);
    EXPECT_EQ(l[i], 0xA0 + i);
  }
  Bytes back(raw.size());
  interleave_bb2(l.data(), w, r.data(), w, w, h, back.data(), static_cast<std::size_t>(w) * 2);
  EXPECT_EQ(back, raw);
}

TEST(CamDecode, ParseBayerNames) {
  Bayer b{};
  ASSERT_TRUE(parse_bayer("rggb", b));
  EXPECT_EQ(b, Bayer::rggb);
  ASSERT_TRUE(parse_bayer("GBRG", b));
  EXPECT_EQ(b, Bayer::gbrg);
  ASSERT_TRUE(parse_bayer("YYYY", b));
  EXPECT_EQ(b, Bayer::none);
  EXPECT_FALSE(parse_bayer("RGB", b));
  EXPECT_FALSE(parse_bayer("RGGBX", b));
  EXPECT_STREQ(to_string(Bayer::grbg), "GRBG");
}

// Two different colour images -> Bayer mosaic each -> bb2 interleave -> deinterleave ->
// demosaic: back to the originals. Bilinear interpolation is exact for linear colour planes,
// so a ramp image must come back within rounding (1) away from the one-pixel border.
TEST(CamDecode, Bb2BayerRoundTripLinearIsExactInside) {
  const int w = 64, h = 48;
  for (Bayer p : {Bayer::rggb, Bayer::grbg, Bayer::gbrg, Bayer::bggr}) {
    SCOPED_TRACE(to_string(p));
    const Bytes L = make_rgb(w, h, 0, 1, 0), R = make_rgb(w, h, 0, 1, 3);
    Bytes ml(static_cast<std::size_t>(w) * h), mr(ml.size()), raw(ml.size() * 2);
    mosaic(L.data(), w * 3, w, h, p, ml.data(), w);
    mosaic(R.data(), w * 3, w, h, p, mr.data(), w);
    interleave_bb2(ml.data(), w, mr.data(), w, w, h, raw.data(), w * 2);
    Bytes dl(ml.size()), dr(ml.size()), ol(L.size()), orr(R.size());
    deinterleave_bb2(raw.data(), w * 2, w, h, dl.data(), w, dr.data(), w);
    demosaic_bilinear(dl.data(), w, w, h, p, ol.data(), w * 3);
    demosaic_bilinear(dr.data(), w, w, h, p, orr.data(), w * 3);
    const Err el = compare(L, ol, w, h), er = compare(R, orr, w, h);
    EXPECT_LE(el.max_interior, 1);
    EXPECT_LE(er.max_interior, 1);
    EXPECT_LT(el.mean, 0.5);
    EXPECT_LT(er.mean, 0.5);
    // The wrong pattern must not pass the same check (the test can fail).
    Bayer wrong = p == Bayer::rggb ? Bayer::bggr : Bayer::rggb;
    demosaic_bilinear(dl.data(), w, w, h, wrong, ol.data(), w * 3);
    EXPECT_GT(compare(L, ol, w, h).max_interior, 5);
  }
}

// A textured image (never clipped): bilinear error is bounded by the second derivatives. For
// f = A sin(kx) cos(0.7ky), the diagonal average errs by about (f_xx + f_yy) / 2 <= 0.745 A k^2
// = 2.3 for A = 80, k = 2 pi / 32; cross and pair averages by less. Plus 1 for rounding: 4.
TEST(CamDecode, Bb2BayerRoundTripTexturedWithinDemosaicError) {
  const int w = 320, h = 240;
  const Bytes L = make_rgb(w, h, 80, 32, 1), R = make_rgb(w, h, 80, 32, 2);
  Bytes ml(static_cast<std::size_t>(w) * h), mr(ml.size()), raw(ml.size() * 2);
  mosaic(L.data(), w * 3, w, h, Bayer::gbrg, ml.data(), w);
  mosaic(R.data(), w * 3, w, h, Bayer::gbrg, mr.data(), w);
  interleave_bb2(ml.data(), w, mr.data(), w, w, h, raw.data(), w * 2);
  Bytes dl(ml.size()), dr(ml.size()), ol(L.size()), orr(R.size());
  deinterleave_bb2(raw.data(), w * 2, w, h, dl.data(), w, dr.data(), w);
  demosaic_bilinear(dl.data(), w, w, h, Bayer::gbrg, ol.data(), w * 3);
  demosaic_bilinear(dr.data(), w, w, h, Bayer::gbrg, orr.data(), w * 3);
  const Err el = compare(L, ol, w, h), er = compare(R, orr, w, h);
  EXPECT_LE(el.max_interior, 4);
  EXPECT_LE(er.max_interior, 4);
  EXPECT_LT(el.mean, 1.5);
  EXPECT_LT(er.mean, 1.5);
}

TEST(CamDecode, MonoPatternIsGreyReplicated) {
  const int w = 8, h = 4;
  Bytes g(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = static_cast<std::uint8_t>(i * 5);
  Bytes rgb(g.size() * 3);
  demosaic_bilinear(g.data(), w, w, h, Bayer::none, rgb.data(), w * 3);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_EQ(rgb[3 * i], g[i]);
    EXPECT_EQ(rgb[3 * i + 2], g[i]);
  }
}

// YUYV reference colours (BT.601 limited range): black, white, saturated red/blue.
TEST(CamDecode, YuyvColours) {
  const std::uint8_t yuyv[] = {16, 128, 16, 128, 235, 128, 235, 128, 81, 90, 81, 240, 41, 240, 41, 110};
  std::uint8_t rgb[8 * 3];
  yuyv_row_to_rgb(yuyv, 8, rgb);
  auto near = [](int a, int b) { return std::abs(a - b) <= 2; };
  EXPECT_TRUE(near(rgb[0], 0) && near(rgb[1], 0) && near(rgb[2], 0));
  EXPECT_TRUE(near(rgb[6], 255) && near(rgb[7], 255) && near(rgb[8], 255));
  EXPECT_TRUE(near(rgb[12], 255) && near(rgb[13], 0) && near(rgb[14], 0)) << int(rgb[12]) << " " << int(rgb[13]) << " " << int(rgb[14]);
  EXPECT_TRUE(near(rgb[18], 0) && near(rgb[19], 0) && near(rgb[20], 255)) << int(rgb[18]) << " " << int(rgb[19]) << " " << int(rgb[20]);
}

// A (2w) x h side-by-side YUYV frame: left half carries one image, right half another.
TEST(CamDecode, SbsYuyvSplitsIntoTwoViews) {
  const int w = 16, h = 6;
  Bytes frame(static_cast<std::size_t>(2 * w) * h * 2);
  auto luma = [](int view, int x, int y) { return static_cast<std::uint8_t>(20 + view * 100 + x * 3 + y * 5); };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < 2 * w; ++x) {
      std::uint8_t* p = frame.data() + (static_cast<std::size_t>(y) * 2 * w + x) * 2;
      p[0] = luma(x >= w, x % w, y);
      p[1] = 128;  // U/V neutral: grey pixels, R = G = B
    }
  }
  Bytes l(static_cast<std::size_t>(w) * h * 3), r(l.size());
  split_sbs_yuyv(frame.data(), static_cast<std::size_t>(4 * w), w, h, hal::PixelFormat::rgb8, false, l.data(), w * 3,
                 r.data(), w * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int exp_l = (298 * (luma(0, x, y) - 16) + 128) >> 8, exp_r = (298 * (luma(1, x, y) - 16) + 128) >> 8;
      ASSERT_EQ(l[(static_cast<std::size_t>(y) * w + x) * 3 + 1], exp_l) << x << "," << y;
      ASSERT_EQ(r[(static_cast<std::size_t>(y) * w + x) * 3 + 0], exp_r) << x << "," << y;
    }
  }
  Bytes gl(static_cast<std::size_t>(w) * h), gr(gl.size());
  split_sbs_yuyv(frame.data(), static_cast<std::size_t>(4 * w), w, h, hal::PixelFormat::gray8, true, gl.data(), w,
                 gr.data(), w);
  EXPECT_EQ(gl[0], luma(1, 0, 0));  // swapped: the first half is the right camera
  EXPECT_EQ(gr[0], luma(0, 0, 0));
  EXPECT_EQ(gr[static_cast<std::size_t>(h - 1) * w + w - 1], luma(0, w - 1, h - 1));
}

TEST(CamDecode, SbsGreySplit) {
  const int w = 10, h = 3;
  Bytes frame(static_cast<std::size_t>(2 * w) * h);
  for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<std::uint8_t>(i);
  Bytes l(static_cast<std::size_t>(w) * h), r(l.size());
  split_sbs_grey(frame.data(), 2 * w, w, h, hal::PixelFormat::gray8, false, l.data(), w, r.data(), w);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      EXPECT_EQ(l[static_cast<std::size_t>(y) * w + x], frame[static_cast<std::size_t>(y) * 2 * w + x]);
      EXPECT_EQ(r[static_cast<std::size_t>(y) * w + x], frame[static_cast<std::size_t>(y) * 2 * w + w + x]);
    }
  }
  Bytes rgb(static_cast<std::size_t>(w) * h * 3), rgb2(rgb.size());
  split_sbs_grey(frame.data(), 2 * w, w, h, hal::PixelFormat::rgb8, false, rgb.data(), w * 3, rgb2.data(), w * 3);
  EXPECT_EQ(rgb2[3 * 2 + 1], frame[w + 2]);
}

}  // namespace
}  // namespace hc::drivers::decode
