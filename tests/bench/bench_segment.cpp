// tests/bench/bench_segment.cpp — CDnet busStation: F-measure of the background+shadow stages vs OpenCV MOG2, one run.
//
// CDnet rules: frames from temporalROI.txt's first number on, pixels inside ROI.bmp, ground-truth
// 85 (outside ROI) and 170 (unknown motion) ignored; positive = 255 (moving); a pixel labelled
// shadow (50) in the ground truth and called foreground is a false positive. Also printed: the
// share of ground-truth shadow pixels each method calls foreground (goal < 5%).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/background.hpp"
#include "firmware/shadow.hpp"

namespace {

using namespace hc::fw;

struct Tally {
  long tp = 0, fp = 0, fn = 0, tn = 0, shadow_gt = 0, shadow_as_fg = 0;
  double ms = 0;
  void add(const cv::Mat& gt, const cv::Mat& roi, const std::uint8_t* fg_is_255, int fg_value) {
    for (int y = 0; y < gt.rows; ++y)
      for (int x = 0; x < gt.cols; ++x) {
        if (roi.at<std::uint8_t>(y, x) == 0) continue;
        const int g = gt.at<std::uint8_t>(y, x);
        if (g == 85 || g == 170) continue;
        const bool pred = fg_is_255[static_cast<std::size_t>(y) * gt.cols + x] == fg_value;
        const bool pos = g == 255;
        tp += pred && pos;
        fp += pred && !pos;
        fn += !pred && pos;
        tn += !pred && !pos;
        if (g == 50) {
          ++shadow_gt;
          shadow_as_fg += pred;
        }
      }
  }
  void print(const char* name, int frames) const {
    const double p = tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 0;
    const double r = tp + fn > 0 ? static_cast<double>(tp) / (tp + fn) : 0;
    const double f = p + r > 0 ? 2 * p * r / (p + r) : 0;
    std::printf("%-40s %7.4f %7.4f %7.4f %9.2f%% %8.3f\n", name, r, p, f,
                shadow_gt > 0 ? 100.0 * shadow_as_fg / shadow_gt : 0.0, ms / frames);
  }
};

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  // Optional overrides for sensitivity studies: --shadow alpha,beta,gamma,max_ratio,threshold (reals).
  ShadowParams sp;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--shadow") {
      double a, b, g, m, th;
      if (std::sscanf(argv[i + 1], "%lf,%lf,%lf,%lf,%lf", &a, &b, &g, &m, &th) == 5) {
        sp.alpha_q8 = static_cast<int>(a * 256 + 0.5);
        sp.beta_q8 = static_cast<int>(b * 256 + 0.5);
        sp.gamma_q8 = static_cast<int>(g * 256 + 0.5);
        sp.max_ratio_q8 = static_cast<int>(m * 256 + 0.5);
        sp.threshold_q8 = static_cast<int>(th * 256 + 0.5);
      }
    }
  const std::string dir = std::string(HC_SHARED_DATA_DIR) + "/cdnet-busStation/";
  cv::Mat roi = cv::imread(dir + "ROI.bmp", cv::IMREAD_GRAYSCALE);
  std::ifstream tr(dir + "temporalROI.txt");
  int first_scored = 0, last_scored = 0;
  if (roi.empty() || !(tr >> first_scored >> last_scored)) {
    std::printf("SKIP: CDnet busStation not found in %s (public data absent)\n", dir.c_str());
    return 0;
  }
  BackgroundModel bg, bg_ns;
  ShadowDetector sd;
  ShadowParams off;
  off.enabled = false;
  auto mog2 = cv::createBackgroundSubtractorMOG2(500, 16, true);
  Tally ours, ours_noshadow, mog;
  std::vector<std::uint8_t> lab, lab_ns;
  int scored = 0, n = 0;
  using Clock = std::chrono::steady_clock;
  for (int i = 1;; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "input/in%06d.png", i);
    std::ifstream probe(dir + name);
    if (!probe) break;
    cv::Mat bgr = cv::imread(dir + name, cv::IMREAD_COLOR);
    if (bgr.empty()) break;
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    const int w = rgb.cols, h = rgb.rows;
    if (i == 1) {
      if (!bg.init(w, h, 3, BackgroundParams{}) || !bg_ns.init(w, h, 3, BackgroundParams{}) ||
          !sd.init(w, h, 3, sp)) {
        std::printf("init failed for %dx%d\n", w, h);
        return 1;
      }
      lab.resize(static_cast<std::size_t>(w) * h);
      lab_ns.resize(lab.size());
    }
    const ImageView<const std::uint8_t> frame{rgb.ptr<std::uint8_t>(), w, h, static_cast<int>(rgb.step), 3};
    auto t0 = Clock::now();
    bg.apply(frame, {lab.data(), w, h, w, 1});
    sd.apply(frame, bg.background(), {lab.data(), w, h, w, 1});
    auto t1 = Clock::now();
    bg_ns.apply(frame, {lab_ns.data(), w, h, w, 1});
    auto t2 = Clock::now();
    cv::Mat m;
    mog2->apply(bgr, m);
    auto t3 = Clock::now();
    ++n;
    if (i < first_scored || i > last_scored) continue;
    std::snprintf(name, sizeof name, "groundtruth/gt%06d.png", i);
    cv::Mat gt = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    if (gt.empty()) continue;
    ++scored;
    using ms = std::chrono::duration<double, std::milli>;
    ours.ms += ms(t1 - t0).count();
    ours_noshadow.ms += ms(t2 - t1).count();
    mog.ms += ms(t3 - t2).count();
    ours.add(gt, roi, lab.data(), kLabelForeground);
    ours_noshadow.add(gt, roi, lab_ns.data(), kLabelForeground);
    mog.add(gt, roi, m.ptr<std::uint8_t>(), 255);  // MOG2: 255 foreground, 127 shadow
  }
  if (scored == 0) {
    std::printf("SKIP: no scored frames (frames %d+ with ground truth) in %s\n", first_scored, dir.c_str());
    return 0;
  }
  std::printf("## CDnet busStation: %d frames read, %d scored (frames %d+, ROI.bmp, 85/170 ignored, GT shadow = negative)\n",
              n, scored, first_scored);
  std::printf("%-40s %7s %7s %7s %10s %8s\n", "method", "recall", "prec", "F", "shadow->fg", "ms/frame");
  ours.print("headcount background + shadow (defaults)", scored);
  ours_noshadow.print("headcount background, shadow off", scored);
  mog.print("OpenCV MOG2 (500, 16, shadows on)", scored);
  return 0;
}
