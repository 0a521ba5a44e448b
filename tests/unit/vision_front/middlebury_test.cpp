// tests/unit/vision_front/middlebury_test.cpp — sanity bound on Middlebury bad-1 of the full-frame matcher (skips without data).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "firmware/disparity_fill.hpp"
#include "firmware/stereo.hpp"
#include "imageio/image_io.hpp"

namespace {

using namespace hc::fw;

// bad-1 in percent: known ground-truth pixels whose disparity is missing or off by more than 1 px.
// With `fill`, the full-frame post-pass runs after the matcher, default parameters.
double bad1(const std::string& scene, const char* l, const char* r, const char* gt, int scale, int max_d, bool fill) {
  const std::string dir = std::string(HC_SHARED_DATA_DIR) + "/middlebury/" + scene + "/";
  hc::drivers::Image L, R, G;
  std::string err;
  if (!hc::drivers::read_image(dir + l, L, err) || !hc::drivers::read_image(dir + r, R, err) ||
      !hc::drivers::read_image(dir + gt, G, err))
    return -1;
  const int w = L.width, h = L.height;
  auto grey = [&](const hc::drivers::Image& im) {
    std::vector<std::uint8_t> g(static_cast<std::size_t>(w) * h);
    to_gray({im.pixels8.data(), w, h, w * im.channels, im.channels}, {g.data(), w, h, w, 1});
    return g;
  };
  const std::vector<std::uint8_t> gl = grey(L), gr = grey(R), gg = grey(G);
  StereoMatcher m;
  StereoParams p;
  p.max_disparity = max_d;
  EXPECT_TRUE(m.init(w, h, p));
  std::vector<std::uint16_t> d(static_cast<std::size_t>(w) * h);
  m.compute({gl.data(), w, h, w, 1}, {gr.data(), w, h, w, 1}, {}, {}, {d.data(), w, h, w, 1});
  if (fill) {
    DisparityFill f;
    DisparityFillParams fp;
    fp.matcher_radius = p.block_radius;
    fp.matcher_max_disparity = p.max_disparity;
    EXPECT_TRUE(f.init(w, h, fp));
    f.apply({d.data(), w, h, w, 1});
  }
  long known = 0, bad = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const int g = gg[i];
    if (g == 0) continue;
    ++known;
    bad += d[i] == 0 || std::abs(d[i] / 16.0 - static_cast<double>(g) / scale) > 1.0;
  }
  return 100.0 * bad / known;
}

TEST(FrontMiddlebury, FullFrameBad1IsSane) {
  const double t = bad1("tsukuba", "im3.png", "im4.png", "disp3.pgm", 16, 16, false);
  if (t < 0) GTEST_SKIP() << "Middlebury data absent under " << HC_SHARED_DATA_DIR << "/middlebury";
  const double v = bad1("venus", "im2.png", "im6.png", "disp2.pgm", 8, 32, false);
  ASSERT_GE(v, 0);
  // The matcher alone: loose bounds that a broken matcher fails (random output is ~90% bad);
  // measured figures are in docs/accuracy.md (hc_bench_stereo).
  EXPECT_LT(t, 20.0) << "tsukuba bad-1 %, matcher alone";
  EXPECT_LT(v, 14.0) << "venus bad-1 %, matcher alone";
}

TEST(FrontMiddlebury, FullFrameFillBeatsStereoBM) {
  const double t = bad1("tsukuba", "im3.png", "im4.png", "disp3.pgm", 16, 16, true);
  if (t < 0) GTEST_SKIP() << "Middlebury data absent under " << HC_SHARED_DATA_DIR << "/middlebury";
  const double v = bad1("venus", "im2.png", "im6.png", "disp2.pgm", 8, 32, true);
  ASSERT_GE(v, 0);
  // With the full-frame fill (defaults; here about 7.3 % / 2.1 %): below OpenCV StereoBM's best
  // block (13.9 % / 20.6 %) and SGBM's sample settings (8.0 % / 10.0 %) on both; the matcher alone
  // is 16.3 % / 10.8 %.
  EXPECT_LT(t, 8.0) << "tsukuba bad-1 %, with the fill";
  EXPECT_LT(v, 4.0) << "venus bad-1 %, with the fill";
}

}  // namespace
