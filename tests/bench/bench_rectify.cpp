// tests/bench/bench_rectify.cpp — rectification and decode checked against OpenCV calib3d/imgproc, and their speed ratios.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "decode/decode.hpp"
#include "rectify/rectify.hpp"

using hc::drivers::RemapTable;
using hc::drivers::Rectification;
using hc::drivers::StereoCalibration;

namespace {

template <typename Fn>
double best_ms(int reps, Fn&& fn) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    best = ms < best ? ms : best;
  }
  return best;
}

double rot_angle_deg(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d = a * b.t();
  const double c = (cv::trace(d)[0] - 1) / 2;
  return std::acos(std::fmin(1.0, std::fmax(-1.0, c))) * 180.0 / M_PI;
}

}  // namespace

int main() {
  const std::string dir = std::string(HC_SHARED_DATA_DIR) + "/chessboard-stereo";
  std::vector<std::vector<cv::Point2f>> pts_l, pts_r;
  cv::Size size;
  const cv::Size board(9, 6);
  for (int i = 1; i <= 14; ++i) {
    char nl[64], nr[64];
    std::snprintf(nl, sizeof nl, "/left%02d.png", i);
    std::snprintf(nr, sizeof nr, "/right%02d.png", i);
    std::FILE* probe = std::fopen((dir + nl).c_str(), "rb");  // the sample set has no pair 10
    if (!probe) continue;
    std::fclose(probe);
    cv::Mat l = cv::imread(dir + nl, cv::IMREAD_GRAYSCALE), r = cv::imread(dir + nr, cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) continue;
    size = l.size();
    std::vector<cv::Point2f> cl, cr;
    if (!cv::findChessboardCorners(l, board, cl) || !cv::findChessboardCorners(r, board, cr)) continue;
    const cv::TermCriteria tc(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
    cv::cornerSubPix(l, cl, {11, 11}, {-1, -1}, tc);
    cv::cornerSubPix(r, cr, {11, 11}, {-1, -1}, tc);
    pts_l.push_back(cl);
    pts_r.push_back(cr);
  }
  if (pts_l.size() < 5) {
    std::printf("bench_rectify: SKIP: %s has fewer than 5 usable chessboard pairs (%zu)\n", dir.c_str(), pts_l.size());
    return 0;
  }
  const float square_mm = 25.0f;  // the sample's square size is unknown; any unit works for the comparison
  std::vector<cv::Point3f> obj;
  for (int y = 0; y < board.height; ++y)
    for (int x = 0; x < board.width; ++x) obj.emplace_back(x * square_mm, y * square_mm, 0.0f);
  std::vector<std::vector<cv::Point3f>> objs(pts_l.size(), obj);
  cv::Mat K1 = cv::initCameraMatrix2D(objs, pts_l, size, 0), K2 = cv::initCameraMatrix2D(objs, pts_r, size, 0);
  cv::Mat D1, D2, R, T, E, F;
  const double rms = cv::stereoCalibrate(objs, pts_l, pts_r, K1, D1, K2, D2, size, R, T, E, F,
                                         cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST |
                                             cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_SAME_FOCAL_LENGTH |
                                             cv::CALIB_RATIONAL_MODEL | cv::CALIB_FIX_K3 | cv::CALIB_FIX_K4 |
                                             cv::CALIB_FIX_K5,
                                         cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  std::printf("stereoCalibrate on %zu chessboard pairs: RMS %.3f px, |T| = %.1f mm (25 mm squares assumed)\n",
              pts_l.size(), rms, cv::norm(T));

  StereoCalibration c;
  c.width = size.width;
  c.height = size.height;
  for (int i = 0; i < 9; ++i) {
    c.K1[i] = K1.at<double>(i / 3, i % 3);
    c.K2[i] = K2.at<double>(i / 3, i % 3);
    c.R[i] = R.at<double>(i / 3, i % 3);
  }
  for (int i = 0; i < 3; ++i) c.T[i] = T.at<double>(i);
  for (int i = 0; i < 8 && i < static_cast<int>(D1.total()); ++i) {
    c.D1[i] = D1.at<double>(i);
    c.D2[i] = D2.at<double>(i);
  }
  Rectification mine;
  std::string err;
  if (!hc::drivers::compute_rectification(c, mine, err)) {
    std::printf("bench_rectify: FAIL: %s\n", err.c_str());
    return 1;
  }
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, -1);
  const cv::Mat mR1(3, 3, CV_64F, mine.R1.data()), mR2(3, 3, CV_64F, mine.R2.data());
  const double d1 = rot_angle_deg(mR1, R1), d2 = rot_angle_deg(mR2, R2);
  std::printf("rectifying rotations vs cv::stereoRectify: R1 differs by %.2e deg (|dR1| = %.1e), R2 by %.2e deg (|dR2| = %.1e)\n",
              d1, cv::norm(mR1 - R1), d2, cv::norm(mR2 - R2));
  std::printf("rectified geometry: mine f=%.2f cx=%.2f cy=%.2f b=%.2f | OpenCV P1 f=%.2f cx=%.2f cy=%.2f b=%.2f\n",
              mine.focal_px, mine.cx_px, mine.cy_px, mine.baseline, P1.at<double>(0, 0), P1.at<double>(0, 2),
              P1.at<double>(1, 2), -P2.at<double>(0, 3) / P2.at<double>(0, 0));

  // Same R1 and projection into OpenCV's initUndistortRectifyMap: the tables must agree.
  cv::Mat Pm = (cv::Mat_<double>(3, 3) << mine.focal_px, 0, mine.cx_px, 0, mine.focal_px, mine.cy_px, 0, 0, 1);
  int status = 0;
  for (int which = 0; which < 2; ++which) {
    RemapTable t;
    hc::drivers::build_rectify_map(c, mine, which, t);
    cv::Mat mx, my;
    cv::initUndistortRectifyMap(which ? K2 : K1, which ? D2 : D1, which ? mR2 : mR1, Pm, size, CV_32FC1, mx, my);
    double worst = 0;
    long n = 0;
    for (int v = 0; v < size.height; ++v)
      for (int u = 0; u < size.width; ++u) {
        double sx, sy;
        if (!t.source(u, v, sx, sy)) continue;
        worst = std::fmax(worst, std::hypot(sx - mx.at<float>(v, u), sy - my.at<float>(v, u)));
        ++n;
      }
    std::printf("camera %d map vs cv::initUndistortRectifyMap: worst %.4f px over %ld pixels (%.1f%% valid)\n", which + 1,
                worst, n, 100.0 * t.valid_fraction());
    if (worst > 0.05) status = 1;
  }
  if (d1 > 0.01 || d2 > 0.01) status = 1;

  // Speed: per-frame remap (ours, Q8 bilinear) vs cv::remap with 16-bit fixed-point maps.
  cv::Mat img = cv::imread(dir + "/left01.png", cv::IMREAD_COLOR);
  if (img.empty() || img.size() != size) return status;
  RemapTable t;
  hc::drivers::build_rectify_map(c, mine, 0, t);
  cv::Mat out(size, CV_8UC3), out_cv(size, CV_8UC3), m1, m2, fx, fy;
  cv::initUndistortRectifyMap(K1, D1, mR1, Pm, size, CV_32FC1, fx, fy);
  cv::convertMaps(fx, fy, m1, m2, CV_16SC2);
  const int reps = 30;
  const double ours_ms = best_ms(reps, [&] { t.apply(img.data, img.step, out.data, out.step, 3); });
  cv::setNumThreads(1);
  const double cv_ms = best_ms(reps, [&] { cv::remap(img, out_cv, m1, m2, cv::INTER_LINEAR); });
  cv::Mat diff;
  cv::absdiff(out, out_cv, diff);
  double maxdiff = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &maxdiff);
  std::printf("remap 640x480 RGB, best of %d: ours %.2f ms, cv::remap (1 thread, CV_16SC2) %.2f ms, ratio %.2f; "
              "max pixel difference %.0f\n", reps, ours_ms, cv_ms, ours_ms / cv_ms, maxdiff);

  // Speed: bb2 deinterleave + bilinear demosaic vs OpenCV's Bayer->RGB (bilinear) on the same mosaic.
  std::vector<std::uint8_t> mosaic(static_cast<std::size_t>(size.area())), raw(mosaic.size() * 2), l(mosaic.size()),
      r(mosaic.size()), rgb(mosaic.size() * 3);
  hc::drivers::decode::mosaic(img.data, img.step, size.width, size.height, hc::drivers::decode::Bayer::rggb,
                              mosaic.data(), size.width);
  hc::drivers::decode::interleave_bb2(mosaic.data(), size.width, mosaic.data(), size.width, size.width, size.height,
                                      raw.data(), size.width * 2);
  const double dec_ms = best_ms(reps, [&] {
    hc::drivers::decode::deinterleave_bb2(raw.data(), size.width * 2, size.width, size.height, l.data(), size.width,
                                          r.data(), size.width);
    hc::drivers::decode::demosaic_bilinear(l.data(), size.width, size.width, size.height,
                                           hc::drivers::decode::Bayer::rggb, rgb.data(), size.width * 3);
  });
  cv::Mat m(size, CV_8UC1, mosaic.data()), cv_rgb;
  const double cvdem_ms = best_ms(reps, [&] { cv::cvtColor(m, cv_rgb, cv::COLOR_BayerBG2RGB); });
  std::printf("deinterleave+demosaic one 640x480 view, best of %d: ours %.2f ms, cv::cvtColor(Bayer->RGB) %.2f ms "
              "(demosaic only), ratio %.2f\n", reps, dec_ms, cvdem_ms, dec_ms / cvdem_ms);
  return status;
}
