// tests/bench/bench_pipeline.cpp — whole-pipeline speed: 640x480, 64 disparities, ~15% foreground vs OpenCV StereoBM
// full-frame on the same images (same run, one core), and 320x240 frames per second; per-stage times (means), and
// the medians of the whole frame (a shared machine's other jobs inflate the means). At 640x480 the two are timed
// frame by frame in turn (pipeline on frame i, then StereoBM on frame i), so that both see the same machine: a
// shared machine's slow and fast phases last seconds, and timing one after the other made the ratio swing.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "firmware/pipeline.hpp"
#include "linux/linux_clock.hpp"

namespace {

struct Frames {
  int w, h;
  std::vector<std::vector<std::uint8_t>> left, right;  // RGB8
};

// A static textured background at 4 px disparity, and textured "people" (rectangles 1/12 of the
// width x 2/5 of the height) at 20 px disparity walking across, covering about `fg_share` of the
// image.
Frames make_frames(int w, int h, int n, double fg_share) {
  Frames f{w, h, {}, {}};
  std::mt19937 rng(5);
  std::vector<std::uint8_t> bg(static_cast<std::size_t>(w + 64) * h), person(static_cast<std::size_t>(w + 64) * h);
  for (auto& p : bg) p = static_cast<std::uint8_t>(60 + rng() % 120);
  for (auto& p : person) p = static_cast<std::uint8_t>(140 + rng() % 110);
  const int pw = w / 12, ph = h * 2 / 5;
  const int n_people = std::max(1, static_cast<int>(fg_share * w * h / (pw * ph) + 0.5));
  for (int k = 0; k < n; ++k) {
    std::vector<std::uint8_t> l(static_cast<std::size_t>(w) * h * 3), r(l.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        std::uint8_t lv = bg[static_cast<std::size_t>(y) * (w + 64) + x + 4];
        std::uint8_t rv = bg[static_cast<std::size_t>(y) * (w + 64) + x];
        for (int p = 0; p < n_people; ++p) {
          const int x0 = (p * w / n_people + 2 * k) % (w - pw), y0 = (p % 2) * (h - ph - 10) / 1 + 5;
          const int yy = y - y0;
          if (yy < 0 || yy >= ph) continue;
          if (x >= x0 + 20 && x < x0 + 20 + pw) lv = person[static_cast<std::size_t>(yy) * (w + 64) + (x - x0)];
          if (x >= x0 && x < x0 + pw) rv = person[static_cast<std::size_t>(yy) * (w + 64) + (x - x0 + 20)];
        }
        for (int c = 0; c < 3; ++c) {
          l[(static_cast<std::size_t>(y) * w + x) * 3 + c] = lv;
          r[(static_cast<std::size_t>(y) * w + x) * 3 + c] = rv;
        }
      }
    f.left.push_back(std::move(l));
    f.right.push_back(std::move(r));
  }
  return f;
}

std::vector<std::uint8_t> background_rgb(const Frames& f, int w, int h) {
  // the first frame with the people painted out: rebuild from the same generator by disabling them
  (void)f;
  std::mt19937 rng(5);
  std::vector<std::uint8_t> bg(static_cast<std::size_t>(w + 64) * h);
  for (auto& p : bg) p = static_cast<std::uint8_t>(60 + rng() % 120);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) out[(static_cast<std::size_t>(y) * w + x) * 3 + c] = bg[static_cast<std::size_t>(y) * (w + 64) + x + 4];
  return out;
}
std::vector<std::uint8_t> background_rgb_right(int w, int h) {
  std::mt19937 rng(5);
  std::vector<std::uint8_t> bg(static_cast<std::size_t>(w + 64) * h);
  for (auto& p : bg) p = static_cast<std::uint8_t>(60 + rng() % 120);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) out[(static_cast<std::size_t>(y) * w + x) * 3 + c] = bg[static_cast<std::size_t>(y) * (w + 64) + x];
  return out;
}

struct Result {
  double ms_per_frame = 0, fg_pct = 0;
  double median_ms = 0;  // robust to the other jobs of a shared machine (the mean is not)
  std::vector<double> frame_ms;  // every timed frame, in order
  double stage_ms[6] = {};
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// `between` (may be empty) runs after each timed frame, untimed here: the peer, timed by itself.
template <typename Between>
Result run_pipeline(const Frames& f, int max_disp, Between between) {
  hc::fw::PipelineConfig c;
  c.width = f.w;
  c.height = f.h;
  c.channels = 3;
  c.focal_px = 513.5 * f.w / 640;
  c.cx_px = f.w / 2.0;
  c.cy_px = f.h / 2.0;
  c.baseline_mm = 120;
  c.fps = 30;
  c.max_disparity = max_disp;
  c.background.learn_frames = 10;
  c.n_lines = 1;
  c.lines[0].p0 = {-3000, 2000, 5000};
  c.lines[0].p1 = {3000, 2000, 5000};
  c.lines[0].in_side = {0, 2000, 4000};
  auto pipe = std::make_unique<hc::fw::Pipeline>();
  Result r;
  if (pipe->init(c) != hc::fw::PipelineStatus::ok) {
    std::printf("pipeline init failed\n");
    return r;
  }
  auto out = std::make_unique<hc::fw::PipelineOutput>();
  const auto bl = background_rgb(f, f.w, f.h), br = background_rgb_right(f.w, f.h);
  hc::fw::FrameIn in;
  in.left = {bl.data(), f.w, f.h, f.w * 3, 3};
  in.right = {br.data(), f.w, f.h, f.w * 3, 3};
  for (int i = 0; i < 12; ++i) pipe->step(in, *out);
  double sum_us = 0, fg = 0, st[6] = {};
  std::vector<double> frame_ms;
  int n = 0;
  for (int pass = 0; pass < 3; ++pass)
    for (std::size_t i = 0; i < f.left.size(); ++i) {
      in.left = {f.left[i].data(), f.w, f.h, f.w * 3, 3};
      in.right = {f.right[i].data(), f.w, f.h, f.w * 3, 3};
      const std::uint64_t t0 = hc::drivers::monotonic_now_us();
      pipe->step(in, *out, hc::drivers::monotonic_now_us);
      const double us = static_cast<double>(hc::drivers::monotonic_now_us() - t0);
      sum_us += us;
      frame_ms.push_back(us / 1000.0);
      fg += out->foreground_px;
      const auto& t = out->times;
      const std::uint32_t v[6] = {t.background_us, t.shadow_us, t.stereo_us, t.label_us, t.track_us, t.count_us};
      for (int k = 0; k < 6; ++k) st[k] += v[k];
      ++n;
      between(i);
    }
  r.ms_per_frame = sum_us / n / 1000.0;
  r.median_ms = median(frame_ms);
  r.frame_ms = frame_ms;
  r.fg_pct = 100.0 * fg / n / (f.w * f.h);
  for (int k = 0; k < 6; ++k) r.stage_ms[k] = st[k] / n / 1000.0;
  return r;
}

// StereoBM gets the grey images ready-made (its time excludes the RGB->grey the pipeline pays).
struct StereoBmPeer {
  cv::Ptr<cv::StereoBM> bm;
  std::vector<cv::Mat> greys_l, greys_r;
  cv::Mat disp;
  std::vector<double> frame_ms;
  StereoBmPeer(const Frames& f, int max_disp) : bm(cv::StereoBM::create(max_disp, 7)) {
    for (std::size_t i = 0; i < f.left.size(); ++i) {
      cv::Mat lg(f.h, f.w, CV_8UC1), rg(f.h, f.w, CV_8UC1);
      hc::fw::to_gray({f.left[i].data(), f.w, f.h, f.w * 3, 3}, {lg.data, f.w, f.h, f.w, 1});
      hc::fw::to_gray({f.right[i].data(), f.w, f.h, f.w * 3, 3}, {rg.data, f.w, f.h, f.w, 1});
      greys_l.push_back(lg);
      greys_r.push_back(rg);
    }
  }
  void run(std::size_t i) {
    const auto t0 = std::chrono::steady_clock::now();
    bm->compute(greys_l[i], greys_r[i], disp);
    frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  double mean_ms() const {
    double s = 0;
    for (const double v : frame_ms) s += v;
    return frame_ms.empty() ? 0 : s / static_cast<double>(frame_ms.size());
  }
};

}  // namespace

int main() {
  cv::setNumThreads(1);  // one core for both
  static const char* kStage[] = {"background", "shadow", "stereo", "label", "track", "count"};
  {
    const Frames f = make_frames(640, 480, 30, 0.15);
    StereoBmPeer bm(f, 64);
    const Result p = run_pipeline(f, 64, [&](std::size_t i) { bm.run(i); });
    std::printf("640x480, 64 disparities, foreground %.1f%% (measured by the background stage)\n", p.fg_pct);
    for (int k = 0; k < 6; ++k) std::printf("  stage_%s_ms=%.3f\n", kStage[k], p.stage_ms[k]);
    std::printf("pipeline_ms_per_frame=%.3f\nstereobm_full_frame_ms=%.3f (grey given; timed in turn with the pipeline)\n",
                p.ms_per_frame, bm.mean_ms());
    std::printf("ratio_pipeline_to_stereobm=%.3f (goal <= 0.25)\n", p.ms_per_frame / bm.mean_ms());
    std::vector<double> paired;
    for (std::size_t i = 0; i < p.frame_ms.size() && i < bm.frame_ms.size(); ++i) paired.push_back(p.frame_ms[i] / bm.frame_ms[i]);
    std::printf("median: pipeline_ms_per_frame=%.3f stereobm_full_frame_ms=%.3f ratio=%.3f; median of per-frame ratios %.3f\n",
                p.median_ms, median(bm.frame_ms), p.median_ms / median(bm.frame_ms), median(paired));
  }
  {
    const Frames f = make_frames(320, 240, 30, 0.15);
    const Result p = run_pipeline(f, 32, [](std::size_t) {});
    std::printf("320x240, 32 disparities, foreground %.1f%%\n", p.fg_pct);
    for (int k = 0; k < 6; ++k) std::printf("  stage_%s_ms=%.3f\n", kStage[k], p.stage_ms[k]);
    std::printf("pipeline_320x240_frames_per_s=%.0f (goal >= 1000)\n", 1000.0 / p.ms_per_frame);
    std::printf("median: pipeline_ms_per_frame=%.3f frames_per_s=%.0f\n", p.median_ms, 1000.0 / p.median_ms);
  }
  return 0;
}
