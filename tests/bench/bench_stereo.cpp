// tests/bench/bench_stereo.cpp — Middlebury bad-1 and stage speed of the front end vs OpenCV StereoBM/SGBM, one run.
//
// usage: hc_bench_stereo              Middlebury accuracy (skipped if data absent) + speed tables
//        hc_bench_stereo --only MODE --reps N --size WxH
//            runs one workload N times and nothing else (for callgrind: instructions / N);
//            MODE = masked | full | front (background+shadow+grey+masked stereo of both cameras) | bm
//            (ci/bench.d/callgrind_front.sh turns two such runs into instructions per frame)
//        hc_bench_stereo --middlebury-only 1 [--stereo U,LR,R] [--fill S,DIFF_Q4,GAP,VERT,BORDERS,MEDIAN_R,TRUNC]
//            the Middlebury table alone, with matcher / full-frame fill parameters overridden
//        hc_bench_stereo --pair NAME,LEFT,RIGHT,TRUTH,SCALE,MAXD [--pair ...]
//            the same table for other pairs instead (e.g. a simulator frame, truth/disparity, scale 16)
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "firmware/background.hpp"
#include "firmware/disparity_fill.hpp"
#include "firmware/shadow.hpp"
#include "firmware/stereo.hpp"

namespace {

using namespace hc::fw;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

template <typename F>
double median_ms(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(ms_since(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// ---------------------------------------------------------------- Middlebury

struct Score {
  double bad1 = 0, bad2 = 0, density = 0;
};

// disp_px(x, y) < 0 = no disparity. Missing counts as bad (the definition).
template <typename F>
Score score(const cv::Mat& gt, int gt_scale, F&& disp_px) {
  long known = 0, b1 = 0, b2 = 0, have = 0;
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x) {
      const int g = gt.at<int>(y, x);
      if (g == 0) continue;
      ++known;
      const double d = disp_px(x, y);
      if (d < 0) {
        ++b1;
        ++b2;
        continue;
      }
      ++have;
      const double e = std::abs(d - static_cast<double>(g) / gt_scale);
      b1 += e > 1.0;
      b2 += e > 2.0;
    }
  return {100.0 * b1 / known, 100.0 * b2 / known, 100.0 * have / known};
}

StereoParams g_override;  // --stereo uniqueness_pct,lr_tolerance_px,block_radius (sensitivity studies)
DisparityFillParams g_fill;  // --fill speckle_max_px,speckle_diff_q4,max_gap_px,vertical,borders,median_radius,truncated

struct Pair {
  std::string name, l, r, gt;  // the truth: 8- or 16-bit, disparity x scale, 0 = unknown
  int scale;
  int max_d;
};

// --pair NAME,LEFT,RIGHT,TRUTH,SCALE,MAXD: score another pair (e.g. a simulator frame and its
// truth/disparity, scale 16) in the same table, paths absolute.
std::vector<Pair> g_pairs;

void middlebury() {
  std::vector<Pair> pairs = {{"tsukuba", "tsukuba/im3.png", "tsukuba/im4.png", "tsukuba/disp3.pgm", 16, 16},
                             {"venus", "venus/im2.png", "venus/im6.png", "venus/disp2.pgm", 8, 32}};
  std::string dir = std::string(HC_SHARED_DATA_DIR) + "/middlebury/";
  if (!g_pairs.empty()) {
    pairs = g_pairs;
    dir.clear();
  }
  std::printf("## Middlebury bad-1 (share of known pixels off by > 1 px or missing; lower is better)\n");
  std::printf("%-8s %5s | %-26s | %-26s | %-26s\n", "scene", "ndisp", "headcount census  b1/b2/dens",
              "StereoBM best blk b1/b2/dens", "StereoSGBM  b1/b2/dens");
  for (const Pair& p : pairs) {
    cv::Mat l = cv::imread(dir + p.l, cv::IMREAD_GRAYSCALE);
    cv::Mat r = cv::imread(dir + p.r, cv::IMREAD_GRAYSCALE);
    cv::Mat gt8 = cv::imread(dir + p.gt, cv::IMREAD_ANYDEPTH), gt;
    if (l.empty() || r.empty() || gt8.empty()) {
      std::printf("SKIP: %s%s not found (public data absent)\n", dir.c_str(), p.l.c_str());
      continue;
    }
    gt8.convertTo(gt, CV_32S);
    // Ours, full-frame, default parameters.
    StereoMatcher m;
    StereoParams sp = g_override;
    sp.max_disparity = p.max_d;
    if (!m.init(l.cols, l.rows, sp)) {
      std::printf("%s: matcher init failed\n", p.name.c_str());
      continue;
    }
    std::vector<std::uint16_t> d(static_cast<std::size_t>(l.cols) * l.rows);
    m.compute({l.ptr<std::uint8_t>(), l.cols, l.rows, static_cast<int>(l.step), 1},
              {r.ptr<std::uint8_t>(), r.cols, r.rows, static_cast<int>(r.step), 1}, {}, {},
              {d.data(), l.cols, l.rows, l.cols, 1});
    const auto ours_px = [&](int x, int y) {
      const int v = d[static_cast<std::size_t>(y) * l.cols + x];
      return v == 0 ? -1.0 : v / 16.0;
    };
    const Score raw = score(gt, p.scale, ours_px);
    // The full-frame post-pass (speckles, background-side gap fill), default or --fill parameters.
    DisparityFill fill;
    DisparityFillParams fp = g_fill;
    if (fp.matcher_max_disparity < 0) {  // --fill ...,-1: no truncated-search test
      fp.matcher_max_disparity = 0;
    } else {
      fp.matcher_radius = sp.block_radius;
      fp.matcher_max_disparity = sp.max_disparity;
    }
    if (!fill.init(l.cols, l.rows, fp)) {
      std::printf("%s: fill init failed\n", p.name.c_str());
      continue;
    }
    fill.apply({d.data(), l.cols, l.rows, l.cols, 1});
    const Score ours = score(gt, p.scale, ours_px);
    // StereoBM: the best block size of 5..21 (generous to the peer), other settings default.
    Score bm_best{101, 101, 0};
    int bm_blk = 0;
    for (int blk : {5, 7, 9, 11, 15, 21}) {
      auto bm = cv::StereoBM::create(std::max(16, (p.max_d + 15) / 16 * 16), blk);
      cv::Mat out;
      bm->compute(l, r, out);
      const Score s = score(gt, p.scale, [&](int x, int y) {
        const int v = out.at<std::int16_t>(y, x);
        return v <= 0 ? -1.0 : v / 16.0;
      });
      if (s.bad1 < bm_best.bad1) {
        bm_best = s;
        bm_blk = blk;
      }
    }
    // SGBM: OpenCV sample settings (block 5, P1 = 8 n^2, P2 = 32 n^2, uniqueness 10, LR 1, speckle 100/2).
    auto sg = cv::StereoSGBM::create(0, std::max(16, (p.max_d + 15) / 16 * 16), 5, 8 * 25, 32 * 25, 1, 63, 10, 100, 2);
    cv::Mat so;
    sg->compute(l, r, so);
    const Score sgs = score(gt, p.scale, [&](int x, int y) {
      const int v = so.at<std::int16_t>(y, x);
      return v <= 0 ? -1.0 : v / 16.0;
    });
    std::printf("%-8s %5d | %6.2f%% %6.2f%% %5.1f%%     | %6.2f%% %6.2f%% %5.1f%% (%2d) | %6.2f%% %6.2f%% %5.1f%%\n", p.name.c_str(),
                p.max_d, ours.bad1, ours.bad2, ours.density, bm_best.bad1, bm_best.bad2, bm_best.density, bm_blk,
                sgs.bad1, sgs.bad2, sgs.density);
    std::printf("%-8s %5s | %6.2f%% %6.2f%% %5.1f%%     (matcher alone, without the fill post-pass)\n", "", "",
                raw.bad1, raw.bad2, raw.density);
  }
}

// ---------------------------------------------------------------- synthetic scene for speed

struct Scene {
  int w, h;
  std::vector<std::uint8_t> bg_l, bg_r;      // RGB background pair (background disparity 8)
  std::vector<std::uint8_t> fr_l, fr_r;      // RGB frame pair with people
  std::vector<std::uint8_t> mask_l, mask_r;  // the people (255), for the stereo-only timing
  double fg_share = 0;
};

Scene make_scene(int w, int h, unsigned seed) {
  Scene s{w, h, {}, {}, {}, {}, {}, {}, 0};
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::mt19937 rng(seed);
  const int gw = w / 3 + 4, gh = h / 3 + 4;
  std::vector<float> grid(static_cast<std::size_t>(gw) * gh);
  std::uniform_real_distribution<float> u(30, 220);
  for (auto& v : grid) v = u(rng);
  auto tex = [&](double x, double y) {
    const double gx = std::clamp(x / 3 + 1, 0.0, gw - 2.0), gy = std::clamp(y / 3 + 1, 0.0, gh - 2.0);
    const int ix = static_cast<int>(gx), iy = static_cast<int>(gy);
    const double fx = gx - ix, fy = gy - iy;
    auto g = [&](int a, int b) { return grid[static_cast<std::size_t>(b) * gw + a]; };
    return (1 - fx) * (1 - fy) * g(ix, iy) + fx * (1 - fy) * g(ix + 1, iy) + (1 - fx) * fy * g(ix, iy + 1) +
           fx * fy * g(ix + 1, iy + 1);
  };
  // People: ellipses at disparities 20..50 (scaled with the image), ~15% of the image in all.
  struct Blob {
    double cx, cy, rx, ry;
    int d;
    std::uint8_t col[3];
  };
  std::vector<Blob> blobs;
  const double sc = w / 640.0;
  for (int i = 0; i < 6; ++i)
    blobs.push_back({(80 + i * 95) * sc, (240 + ((i % 2) ? 50 : -40)) * sc, 34 * sc, 72 * sc,
                     static_cast<int>((20 + i * 6) * sc),
                     {static_cast<std::uint8_t>(60 + 30 * i), static_cast<std::uint8_t>(200 - 25 * i), 90}});
  s.bg_l.resize(n * 3);
  s.bg_r.resize(n * 3);
  s.fr_l.resize(n * 3);
  s.fr_r.resize(n * 3);
  s.mask_l.assign(n, 0);
  s.mask_r.assign(n, 0);
  const int dbg = static_cast<int>(8 * sc);
  long fg = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const double tl = tex(x, y), tr = tex(x + dbg, y);
      for (int c = 0; c < 3; ++c) {
        s.bg_l[3 * i + c] = static_cast<std::uint8_t>(tl * (0.8 + 0.1 * c));
        s.bg_r[3 * i + c] = static_cast<std::uint8_t>(tr * (0.8 + 0.1 * c));
      }
      std::memcpy(&s.fr_l[3 * i], &s.bg_l[3 * i], 3);
      std::memcpy(&s.fr_r[3 * i], &s.bg_r[3 * i], 3);
      for (const Blob& b : blobs) {
        for (int side = 0; side < 2; ++side) {
          const double bx = side == 0 ? b.cx : b.cx - b.d;
          const double ex = (x - bx) / b.rx, ey = (y - b.cy) / b.ry;
          if (ex * ex + ey * ey > 1) continue;
          const double t = tex(side == 0 ? x * 1.7 + 500 : (x + b.d) * 1.7 + 500, y * 1.7 + 300);
          std::uint8_t* px = side == 0 ? &s.fr_l[3 * i] : &s.fr_r[3 * i];
          for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>(std::min(255.0, b.col[c] * 0.5 + t * 0.5));
          (side == 0 ? s.mask_l : s.mask_r)[i] = kLabelForeground;
        }
      }
      fg += s.mask_l[i] == kLabelForeground;
    }
  s.fg_share = static_cast<double>(fg) / static_cast<double>(n);
  return s;
}

// The front end of both cameras, as the pipeline runs it.
struct Front {
  BackgroundModel bg_l, bg_r;
  ShadowDetector sh_l, sh_r;
  StereoMatcher st;
  std::vector<std::uint8_t> lab_l, lab_r, g_l, g_r;
  std::vector<std::uint16_t> disp;
  int w = 0, h = 0;
  double t_bg = 0, t_sh = 0, t_gray = 0, t_st = 0;

  bool init(const Scene& s, int max_d) {
    w = s.w;
    h = s.h;
    BackgroundParams bp;
    bp.learn_frames = 20;
    StereoParams sp;
    sp.max_disparity = max_d;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    lab_l.resize(n);
    lab_r.resize(n);
    g_l.resize(n);
    g_r.resize(n);
    disp.resize(n);
    return bg_l.init(w, h, 3, bp) && bg_r.init(w, h, 3, bp) && sh_l.init(w, h, 3, ShadowParams{}) &&
           sh_r.init(w, h, 3, ShadowParams{}) && st.init(w, h, sp);
  }
  void learn(const Scene& s) {
    while (bg_l.learning()) {
      bg_l.apply(cv3(s.bg_l), v8(lab_l));
      bg_r.apply(cv3(s.bg_r), v8(lab_r));
    }
  }
  ImageView<const std::uint8_t> cv3(const std::vector<std::uint8_t>& v) const { return {v.data(), w, h, 3 * w, 3}; }
  ImageView<std::uint8_t> v8(std::vector<std::uint8_t>& v) const { return {v.data(), w, h, w, 1}; }
  void step(const Scene& s, bool timed) {
    auto t0 = Clock::now();
    bg_l.apply(cv3(s.fr_l), v8(lab_l));
    bg_r.apply(cv3(s.fr_r), v8(lab_r));
    auto t1 = Clock::now();
    sh_l.apply(cv3(s.fr_l), bg_l.background(), v8(lab_l));
    sh_r.apply(cv3(s.fr_r), bg_r.background(), v8(lab_r));
    auto t2 = Clock::now();
    to_gray(cv3(s.fr_l), v8(g_l));
    to_gray(cv3(s.fr_r), v8(g_r));
    auto t3 = Clock::now();
    st.compute(v8(g_l), v8(g_r), v8(lab_l), v8(lab_r), {disp.data(), w, h, w, 1});
    auto t4 = Clock::now();
    if (timed) {
      using ms = std::chrono::duration<double, std::milli>;
      t_bg += ms(t1 - t0).count();
      t_sh += ms(t2 - t1).count();
      t_gray += ms(t3 - t2).count();
      t_st += ms(t4 - t3).count();
    }
  }
};

void speed(int w, int h, int max_d, int reps) {
  const Scene s = make_scene(w, h, 11);
  std::vector<std::uint8_t> gl(static_cast<std::size_t>(w) * h), gr(gl.size());
  to_gray({s.fr_l.data(), w, h, 3 * w, 3}, {gl.data(), w, h, w, 1});
  to_gray({s.fr_r.data(), w, h, 3 * w, 3}, {gr.data(), w, h, w, 1});
  cv::Mat L(h, w, CV_8UC1, gl.data()), R(h, w, CV_8UC1, gr.data()), out;
  auto bm = cv::StereoBM::create(max_d, 9);
  const double t_bm = median_ms(reps, [&] { bm->compute(L, R, out); });
  StereoMatcher m;
  StereoParams sp;
  sp.max_disparity = max_d;
  if (!m.init(w, h, sp)) {
    std::printf("matcher init failed at %dx%d\n", w, h);
    return;
  }
  std::vector<std::uint16_t> d(gl.size());
  const ImageView<const std::uint8_t> vl{gl.data(), w, h, w, 1}, vr{gr.data(), w, h, w, 1};
  const ImageView<const std::uint8_t> ml{s.mask_l.data(), w, h, w, 1}, mr{s.mask_r.data(), w, h, w, 1};
  const ImageView<std::uint16_t> vd{d.data(), w, h, w, 1};
  const double t_full = median_ms(reps, [&] { m.compute(vl, vr, {}, {}, vd); });
  DisparityFill fill;
  DisparityFillParams fp = g_fill;
  fp.matcher_radius = sp.block_radius;
  fp.matcher_max_disparity = fp.matcher_max_disparity < 0 ? 0 : sp.max_disparity;
  if (!fill.init(w, h, fp)) {
    std::printf("fill init failed at %dx%d\n", w, h);
    return;
  }
  m.compute(vl, vr, {}, {}, vd);
  const std::vector<std::uint16_t> full = d;
  const double t_fill = median_ms(reps, [&] {
    d = full;  // the same full-frame output each time (a copy of w x h values, included)
    fill.apply(vd);
  });
  const double t_mask = median_ms(reps, [&] { m.compute(vl, vr, ml, mr, vd); });
  Front f;
  if (!f.init(s, max_d)) {
    std::printf("front init failed\n");
    return;
  }
  f.learn(s);
  for (int i = 0; i < 5; ++i) f.step(s, false);
  const auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) f.step(s, true);
  const double t_front = ms_since(t0) / reps;
  long fg = 0, sh = 0;
  for (std::size_t i = 0; i < f.lab_l.size(); ++i) {
    fg += f.lab_l[i] == kLabelForeground;
    sh += f.lab_l[i] == kLabelShadow;
  }
  std::printf("\n## Stage speed %dx%d, %d disparities, one core, %d reps (people mask %.1f%% of the image;"
              " front-end refined foreground %.1f%%)\n",
              w, h, max_d, reps, 100 * s.fg_share, 100.0 * fg / static_cast<double>(f.lab_l.size()));
  std::printf("%-52s %9.3f ms  1.00\n", "OpenCV StereoBM full-frame (block 9)", t_bm);
  std::printf("%-52s %9.3f ms  %.3f x BM\n", "headcount stereo full-frame", t_full, t_full / t_bm);
  std::printf("%-52s %9.3f ms  %.3f x BM\n", "  + full-frame fill post-pass (defaults or --fill)", t_fill, t_fill / t_bm);
  std::printf("%-52s %9.3f ms  %.3f x BM\n", "headcount subtraction stereo (people masks)", t_mask, t_mask / t_bm);
  std::printf("%-52s %9.3f ms  %.3f x BM\n", "front end, both cameras: background + shadow + grey + stereo", t_front,
              t_front / t_bm);
  std::printf("  per stage (both cameras): background %.3f ms, shadow %.3f ms, grey %.3f ms, stereo %.3f ms\n",
              f.t_bg / reps, f.t_sh / reps, f.t_gray / reps, f.t_st / reps);
  (void)sh;
}

int only(const std::string& mode, int reps, int w, int h) {
  const Scene s = make_scene(w, h, 11);
  const int max_d = w >= 640 ? 64 : 32;
  Front f;
  if (!f.init(s, max_d)) return 1;
  std::vector<std::uint8_t> gl(static_cast<std::size_t>(w) * h), gr(gl.size());
  to_gray({s.fr_l.data(), w, h, 3 * w, 3}, {gl.data(), w, h, w, 1});
  to_gray({s.fr_r.data(), w, h, 3 * w, 3}, {gr.data(), w, h, w, 1});
  const ImageView<const std::uint8_t> vl{gl.data(), w, h, w, 1}, vr{gr.data(), w, h, w, 1};
  const ImageView<const std::uint8_t> ml{s.mask_l.data(), w, h, w, 1}, mr{s.mask_r.data(), w, h, w, 1};
  const ImageView<std::uint16_t> vd{f.disp.data(), w, h, w, 1};
  if (mode == "front") f.learn(s);
  cv::Mat L(h, w, CV_8UC1, gl.data()), R(h, w, CV_8UC1, gr.data()), out;
  auto bm = cv::StereoBM::create(max_d, 9);
  for (int i = 0; i < reps; ++i) {
    if (mode == "bm")
      bm->compute(L, R, out);
    else if (mode == "masked")
      f.st.compute(vl, vr, ml, mr, vd);
    else if (mode == "full")
      f.st.compute(vl, vr, {}, {}, vd);
    else if (mode == "front")
      f.step(s, false);
    else
      return 2;
  }
  std::printf("ran %s %d times at %dx%d, %d disparities\n", mode.c_str(), reps, w, h, max_d);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the issue asks (OpenCV would otherwise use both)
  std::string mode;
  int reps = 0, w = 640, h = 480;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--only")) mode = argv[i + 1];
    if (!std::strcmp(argv[i], "--reps")) reps = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--size")) std::sscanf(argv[i + 1], "%dx%d", &w, &h);
    if (!std::strcmp(argv[i], "--stereo"))
      std::sscanf(argv[i + 1], "%d,%d,%d", &g_override.uniqueness_pct, &g_override.lr_tolerance_px,
                  &g_override.block_radius);
    if (!std::strcmp(argv[i], "--fill")) {
      int vert = g_fill.vertical, bord = g_fill.borders;
      int trunc = 1;
      std::sscanf(argv[i + 1], "%d,%d,%d,%d,%d,%d,%d", &g_fill.speckle_max_px, &g_fill.speckle_diff_q4, &g_fill.max_gap_px,
                  &vert, &bord, &g_fill.median_radius, &trunc);
      g_fill.matcher_max_disparity = trunc ? 0 : -1;
      g_fill.vertical = vert != 0;
      g_fill.borders = bord != 0;
    }
    if (!std::strcmp(argv[i], "--pair")) {
      char n[256], a[1024], b[1024], c[1024];
      int sc = 0, md = 0;
      if (std::sscanf(argv[i + 1], "%255[^,],%1023[^,],%1023[^,],%1023[^,],%d,%d", n, a, b, c, &sc, &md) == 6)
        g_pairs.push_back({n, a, b, c, sc, md});
      mode = "middlebury";
    }
    if (!std::strcmp(argv[i], "--middlebury-only")) mode = "middlebury";
  }
  if (mode == "middlebury") {
    middlebury();
    return 0;
  }
  if (!mode.empty()) return only(mode, reps > 0 ? reps : 10, w, h);
  middlebury();
  speed(640, 480, 64, reps > 0 ? reps : 30);
  speed(320, 240, 32, reps > 0 ? reps * 4 : 200);
  return 0;
}
