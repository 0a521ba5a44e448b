// drivers/rectify/rectify.cpp — calibration I/O (cv::FileStorage), Bouguet rectification, fixed-point remap.
#include "rectify/rectify.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

namespace hc::drivers {

namespace {

using Mat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Mat3 to_mat(const std::array<double, 9>& a) { return Eigen::Map<const Mat3>(a.data()); }
std::array<double, 9> from_mat(const Mat3& m) {
  std::array<double, 9> a{};
  Eigen::Map<Mat3>(a.data()) = m;
  return a;
}

Eigen::Vector3d log_rotation(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Mat3 exp_rotation(const Eigen::Vector3d& w) {
  const double n = w.norm();
  if (n < 1e-15) return Mat3::Identity();
  return Eigen::AngleAxisd(n, w / n).toRotationMatrix();
}

// What a calibration file may hold: a few kB of text (stereo_calib's are ~2 kB). FileStorage reads
// the whole file and builds its node tree before anything can be checked, so a larger file (a
// wrong path to a recording, say) is refused unread.
constexpr long kMaxCalibrationBytes = 1 << 20;
// The largest matrix a calibration has (D with 14 coefficients; K, R are 3x3).
constexpr int kMaxMatrixElements = 64;
constexpr int kMaxImageSide = 65535;  // hal::CameraInfo's width and height are 16-bit

// Reads the matrix `key` (an opencv-matrix node) into out[0 .. rows*cols) (at least that many
// elements; with exact = true exactly 4, 5, 8 or more with zeros past the 8th, for a distortion
// vector: then `out` has 8 entries, the unused ones 0). nullptr when the node is absent or
// malformed, else the reason it is unusable.
//
// The declared size is checked before cv::read() sees the node: OpenCV allocates rows x cols
// before it compares that with the number of values given, so "rows: 100000, cols: 100000"
// asked for 80 GB (found by tests/fuzz/fuzz_calibration.cpp).
enum class Got { absent, ok, bad };
Got read_matrix(const cv::FileNode& n, int rows, int cols, bool dist, double* out, std::string& why) {
  if (n.empty()) return Got::absent;
  why = "is not a matrix";
  if (!n.isMap() || !n["sizes"].empty()) return Got::bad;
  const cv::FileNode r = n["rows"], c = n["cols"];
  if (!r.isInt() || !c.isInt()) return Got::bad;
  const int nr = static_cast<int>(r), nc = static_cast<int>(c);
  if (nr < 1 || nc < 1 || nr > kMaxMatrixElements || nc > kMaxMatrixElements || nr * nc > kMaxMatrixElements) {
    why = "declares " + std::to_string(nr) + "x" + std::to_string(nc) + " elements (at most " +
          std::to_string(kMaxMatrixElements) + ")";
    return Got::bad;
  }
  cv::Mat m;
  n >> m;
  if (m.empty()) return Got::bad;
  m.convertTo(m, CV_64F);
  m = m.reshape(1, 1);
  const int k = static_cast<int>(m.total());
  if (dist) {
    if (k != 4 && k != 5 && k != 8 && !(k > 8 && cv::countNonZero(m.colRange(8, k)) == 0)) {
      why = "has " + std::to_string(k) + " coefficients (4, 5 or 8)";
      return Got::bad;
    }
  } else if (k < rows * cols) {
    why = "is not " + std::to_string(rows) + "x" + std::to_string(cols);
    return Got::bad;
  }
  const int used = dist ? (k < 8 ? k : 8) : rows * cols;
  for (int i = 0; i < used; ++i) {
    if (!std::isfinite(m.at<double>(0, i))) {
      why = "has a number that is not finite";  // .nan / .inf: the rectification would be all NaN
      return Got::bad;
    }
  }
  if (dist) std::fill(out, out + 8, 0.0);
  for (int i = 0; i < used; ++i) out[i] = m.at<double>(0, i);
  return Got::ok;
}

// The "FILE(LINE): what" of a FileStorage parse error, or "". OpenCV 4.6's
// FileStorage::Impl::parseError hands cv::error() the message as the function name and the
// function name as the message, so it is in e.func there; either is taken.
std::string parse_error_at(const cv::Exception& e) {
  if (e.code != cv::Error::StsParseError) return "";
  for (const std::string* s : {&e.func, &e.err}) {
    if (s->find("): ") != std::string::npos) return *s;
  }
  return "";
}

// OpenCV 4.6's parsers loop for ever on some malformed files (YAML "%YAML:1.0\n s:3\n5, -\n")
// and read through a null pointer on others (XML ending inside an attribute, as in
// "<?xml n=\"\"?><opencv_storage><e><K d="); both found by tests/fuzz/fuzz_calibration.cpp. A
// parse can be neither interrupted nor survived, so a child process parses the file first (with
// the default action for crash signals: it just dies): killed if it has not finished within
// kParseTimeoutMs, and the file refused unless it exited normally; else the parse is repeated
// here (a few ms for a calibration). False with err when the file was refused.
constexpr int kParseTimeoutMs = 2000;
bool parser_finishes(const std::string& path, std::string& err) {
  const pid_t pid = ::fork();
  if (pid < 0) return true;  // no process to spare: parse unguarded, as before
  if (pid == 0) {
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, SIG_DFL);
    try {
      cv::FileStorage fs(path, cv::FileStorage::READ);
    } catch (...) {
    }
    ::_exit(0);
  }
  for (int waited_ms = 0;; waited_ms += 2) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0) return true;
    if (r == pid) {
      err = path + ": not a readable OpenCV calibration file (OpenCV's parser crashed on it" +
            (WIFSIGNALED(status) ? ", signal " + std::to_string(WTERMSIG(status)) : std::string()) + ")";
      return false;
    }
    if (r < 0 && errno != EINTR) return true;  // reaped elsewhere (SIGCHLD ignored): nothing known
    if (waited_ms >= kParseTimeoutMs) break;
    ::usleep(2000);
  }
  ::kill(pid, SIGKILL);
  while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
  }
  err = path + ": not a readable OpenCV calibration file (OpenCV's parser did not finish within " +
        std::to_string(kParseTimeoutMs / 1000) + " s)";
  return false;
}

cv::FileNode first_of(const cv::FileStorage& fs, const char* a, const char* b) {
  cv::FileNode n = fs[a];
  if (n.empty() && b) n = fs[b];
  return n;
}

}  // namespace

bool read_calibration(const std::string& paths, StereoCalibration& out, std::string& err) {
  StereoCalibration c;
  bool k1 = false, d1 = false, k2 = false, d2 = false, r = false, t = false;
  std::size_t start = 0;
  while (start <= paths.size()) {
    std::size_t comma = paths.find(',', start);
    const std::string path = paths.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? paths.size() + 1 : comma + 1;
    if (path.empty()) continue;
    std::FILE* probe = std::fopen(path.c_str(), "rb");
    if (!probe) {
      err = path + ": cannot open calibration file";
      return false;
    }
    const bool sized = std::fseek(probe, 0, SEEK_END) == 0;
    const long bytes = sized ? std::ftell(probe) : -1;
    std::fclose(probe);
    if (bytes > kMaxCalibrationBytes) {
      err = path + ": " + std::to_string(bytes) + " bytes, too large for a calibration file (at most " +
            std::to_string(kMaxCalibrationBytes) + ")";
      return false;
    }
    if (!parser_finishes(path, err)) return false;
    try {
      cv::FileStorage fs(path, cv::FileStorage::READ);
      if (!fs.isOpened()) {
        err = path + ": cannot open calibration file";
        return false;
      }
      struct Want {
        const char* key;
        const char* alt;
        int rows, cols;
        bool dist;
        double* out;
        bool* got;
      };
      const Want want[] = {{"K1", "M1", 3, 3, false, c.K1.data(), &k1}, {"K2", "M2", 3, 3, false, c.K2.data(), &k2},
                           {"D1", nullptr, 1, 8, true, c.D1.data(), &d1}, {"D2", nullptr, 1, 8, true, c.D2.data(), &d2},
                           {"R", nullptr, 3, 3, false, c.R.data(), &r},   {"T", nullptr, 3, 1, false, c.T.data(), &t}};
      for (const Want& w : want) {
        std::string why;
        const cv::FileNode n = first_of(fs, w.key, w.alt);
        const Got g = read_matrix(n, w.rows, w.cols, w.dist, w.out, why);
        if (g == Got::bad) {
          err = path + ": " + (fs[w.key].empty() ? w.alt : w.key) + " " + why;
          return false;
        }
        if (g == Got::ok) *w.got = true;
      }
      cv::FileNode sz = first_of(fs, "image_size", "imageSize");
      cv::FileNode wn, hn;
      if (!sz.empty()) {
        if (sz.isSeq() && sz.size() == 2) {
          wn = sz[0];
          hn = sz[1];
        }
      } else if (!fs["image_width"].empty() || !fs["image_height"].empty()) {
        wn = fs["image_width"];
        hn = fs["image_height"];
      }
      if (!sz.empty() || !wn.empty() || !hn.empty()) {
        // FileNode's int conversion gives INT_MAX for a string and rounds a real: only integers count.
        const bool ints = wn.isInt() && hn.isInt();
        const int w = ints ? static_cast<int>(wn) : 0, h = ints ? static_cast<int>(hn) : 0;
        const bool unstated = ints && w == 0 && h == 0;  // what write_calibration writes for "no size"
        if (!unstated && (!ints || w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide)) {
          err = path + ": the image size is not [width, height] in pixels (1.." + std::to_string(kMaxImageSide) +
                ", or 0 0 for none)";
          return false;
        }
        c.width = w;
        c.height = h;
      }
    } catch (const cv::Exception& e) {
      // One line, located: "FILE(LINE): what" for a parse error, else "FILE: ... (what)". e.msg
      // would add OpenCV's own source position and a newline.
      const std::string located = parse_error_at(e);
      if (located.rfind(path + "(", 0) == 0) {
        err = located + " (not a readable OpenCV calibration file)";
      } else {
        err = path + ": not a readable OpenCV calibration file (" + e.err + ")";
      }
      return false;
    } catch (const std::exception& e) {
      // OpenCV's own failures that are not cv::Exception: its 4.6 YAML parser throws
      // std::length_error on an empty key (":") inside a nested map, past another key (found by
      // tests/fuzz/fuzz_calibration.cpp); std::bad_alloc likewise.
      err = path + ": not a readable OpenCV calibration file (the parser failed: " + e.what() + ")";
      return false;
    }
  }
  const char* missing = !k1 ? "K1 (or M1)" : !d1 ? "D1 (4, 5 or 8 coefficients)" : !k2 ? "K2 (or M2)"
                        : !d2 ? "D2 (4, 5 or 8 coefficients)" : !r ? "R (3x3)" : !t ? "T (3x1)" : nullptr;
  if (missing) {
    err = paths + ": calibration lacks " + missing;
    return false;
  }
  out = c;
  return true;
}

bool write_calibration(const std::string& path, const StereoCalibration& c, std::string& err) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) {
      err = path + ": cannot write";
      return false;
    }
    auto m = [](const double* d, int rows, int cols) { return cv::Mat(rows, cols, CV_64F, const_cast<double*>(d)).clone(); };
    fs << "image_size" << "[" << c.width << c.height << "]";
    fs << "K1" << m(c.K1.data(), 3, 3) << "D1" << m(c.D1.data(), 1, 8);
    fs << "K2" << m(c.K2.data(), 3, 3) << "D2" << m(c.D2.data(), 1, 8);
    fs << "R" << m(c.R.data(), 3, 3) << "T" << m(c.T.data(), 3, 1);
  } catch (const cv::Exception& e) {
    err = path + ": " + e.msg;
    return false;
  }
  return true;
}

bool compute_rectification(const StereoCalibration& c, Rectification& out, std::string& err) {
  if (c.width <= 0 || c.height <= 0) {
    err = "calibration has no image size";
    return false;
  }
  const Mat3 R = to_mat(c.R);
  if ((R * R.transpose() - Mat3::Identity()).norm() > 1e-3 || R.determinant() < 0) {
    err = "calibration R is not a rotation";
    return false;
  }
  if (c.K1[0] <= 0 || c.K1[4] <= 0 || c.K2[0] <= 0 || c.K2[4] <= 0) {
    err = "calibration K1/K2 have no positive focal length";
    return false;
  }
  const Eigen::Vector3d T(c.T[0], c.T[1], c.T[2]);
  const double b = T.norm();
  if (b <= 0) {
    err = "calibration T is zero";
    return false;
  }
  // Bouguet: split R into two half rotations, then turn both so the baseline lies on x.
  const Mat3 r_half = exp_rotation(-0.5 * log_rotation(R));
  const Eigen::Vector3d t = r_half * T;
  const int idx = std::fabs(t.x()) > std::fabs(t.y()) ? 0 : 1;
  Eigen::Vector3d uu = Eigen::Vector3d::Zero();
  uu[idx] = t[idx] > 0 ? 1.0 : -1.0;
  Eigen::Vector3d ww = t.cross(uu);
  const double nw = ww.norm();
  if (nw > 0) ww *= std::acos(std::fabs(t[idx]) / t.norm()) / nw;
  const Mat3 wR = exp_rotation(ww);
  out.R1 = from_mat(wR * r_half.transpose());
  out.R2 = from_mat(wR * r_half);
  out.focal_px = std::fmin(c.K1[4], c.K2[4]);
  out.cx_px = (c.width - 1) * 0.5;
  out.cy_px = (c.height - 1) * 0.5;
  out.baseline = b;
  return true;
}

void distort_point(const std::array<double, 8>& D, double x, double y, double& xd, double& yd) {
  const double r2 = x * x + y * y;
  const double radial = (1 + r2 * (D[0] + r2 * (D[1] + r2 * D[4]))) / (1 + r2 * (D[5] + r2 * (D[6] + r2 * D[7])));
  xd = x * radial + 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
  yd = y * radial + D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
}

void undistort_point(const std::array<double, 8>& D, double xd, double yd, double& x, double& y) {
  x = xd;
  y = yd;
  for (int i = 0; i < 50; ++i) {
    const double r2 = x * x + y * y;
    const double inv = (1 + r2 * (D[5] + r2 * (D[6] + r2 * D[7]))) / (1 + r2 * (D[0] + r2 * (D[1] + r2 * D[4])));
    const double dx = 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
    const double dy = D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
    x = (xd - dx) * inv;
    y = (yd - dy) * inv;
  }
}

void RemapTable::set(int i, double sx, double sy, bool ok) {
  Entry& e = entries_[static_cast<std::size_t>(i)];
  e = Entry{-1, -1, 0, 0};
  if (!ok || !(sx >= 0) || !(sy >= 0) || sx > src_width_ - 1 || sy > src_height_ - 1) return;
  const long fx_q8 = std::lround(sx * 256.0);
  const long fy_q8 = std::lround(sy * 256.0);
  long x0 = fx_q8 >> 8, y0 = fy_q8 >> 8;
  long wx = fx_q8 & 255, wy = fy_q8 & 255;
  // Keep the 2x2 neighbourhood inside the source: a sample on the last column/row uses weight 256.
  if (x0 >= src_width_ - 1) { x0 = src_width_ - 2; wx = 256; }
  if (y0 >= src_height_ - 1) { y0 = src_height_ - 2; wy = 256; }
  e.x_px = static_cast<std::int16_t>(x0);
  e.y_px = static_cast<std::int16_t>(y0);
  e.wx_q8 = static_cast<std::uint16_t>(wx);
  e.wy_q8 = static_cast<std::uint16_t>(wy);
}

void RemapTable::apply(const std::uint8_t* src, std::size_t src_stride, std::uint8_t* dst, std::size_t dst_stride,
                       int ch) const {
  const Entry* e = entries_.data();
  for (int v = 0; v < height_; ++v) {
    std::uint8_t* out = dst + static_cast<std::size_t>(v) * dst_stride;
    for (int u = 0; u < width_; ++u, ++e, out += ch) {
      if (e->x_px < 0) {
        for (int k = 0; k < ch; ++k) out[k] = 0;
        continue;
      }
      const std::size_t sy = static_cast<std::size_t>(e->y_px);
      const std::size_t sx = static_cast<std::size_t>(e->x_px);
      const std::uint8_t* p = src + sy * src_stride + sx * static_cast<std::size_t>(ch);
      const std::uint8_t* q = p + src_stride;
      const std::uint32_t wx = e->wx_q8, wy = e->wy_q8;
      for (int k = 0; k < ch; ++k) {
        const std::uint32_t top = p[k] * (256u - wx) + p[k + ch] * wx;
        const std::uint32_t bot = q[k] * (256u - wx) + q[k + ch] * wx;
        out[k] = static_cast<std::uint8_t>((top * (256u - wy) + bot * wy + 32768u) >> 16);
      }
    }
  }
}

double RemapTable::valid_fraction() const {
  if (entries_.empty()) return 0;
  std::size_t n = 0;
  for (const Entry& e : entries_) n += e.x_px >= 0;
  return static_cast<double>(n) / static_cast<double>(entries_.size());
}

void build_rectify_map(const StereoCalibration& c, const Rectification& r, int which, RemapTable& out) {
  const Mat3 Ri = to_mat(which == 0 ? r.R1 : r.R2).transpose();
  const std::array<double, 9>& K = which == 0 ? c.K1 : c.K2;
  const std::array<double, 8>& D = which == 0 ? c.D1 : c.D2;
  out.build(c.width, c.height, c.width, c.height, [&](double u, double v, double& sx, double& sy) {
    const Eigen::Vector3d X = Ri * Eigen::Vector3d((u - r.cx_px) / r.focal_px, (v - r.cy_px) / r.focal_px, 1.0);
    if (X.z() <= 1e-9) return false;
    double xd = 0, yd = 0;
    distort_point(D, X.x() / X.z(), X.y() / X.z(), xd, yd);
    sx = K[0] * xd + K[1] * yd + K[2];
    sy = K[4] * yd + K[5];
    return true;
  });
}

void build_distort_map(const StereoCalibration& c, const Rectification& r, int which, double f_px, double cx_px,
                       double cy_px, RemapTable& out) {
  const Mat3 Ri = to_mat(which == 0 ? r.R1 : r.R2);
  const std::array<double, 9>& K = which == 0 ? c.K1 : c.K2;
  const std::array<double, 8>& D = which == 0 ? c.D1 : c.D2;
  out.build(c.width, c.height, c.width, c.height, [&](double u, double v, double& sx, double& sy) {
    const double yd = (v - K[5]) / K[4];
    const double xd = (u - K[2] - K[1] * yd) / K[0];
    double x = 0, y = 0;
    undistort_point(D, xd, yd, x, y);
    const Eigen::Vector3d Y = Ri * Eigen::Vector3d(x, y, 1.0);
    if (Y.z() <= 1e-9) return false;
    sx = f_px * Y.x() / Y.z() + cx_px;
    sy = f_px * Y.y() / Y.z() + cy_px;
    return true;
  });
}

}  // namespace hc::drivers
