// drivers/rectify/rectify.hpp — stereo calibration files, Bouguet rectification, integer remap tables.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hc::drivers {

// OpenCV's stereo-calibration form. Camera 2 coordinates: X2 = R * X1 + T (T in the unit the
// chessboard square size was given in: give it in millimetres). D: k1 k2 p1 p2 [k3 [k4 k5 k6]].
struct StereoCalibration {
  int width = 0;   // image size the calibration was made at; 0 = not stated in the file
  int height = 0;
  std::array<double, 9> K1{}, K2{};  // row-major 3x3
  std::array<double, 8> D1{}, D2{};  // unused trailing coefficients are 0
  std::array<double, 9> R{};
  std::array<double, 3> T{};
};

// Reads one file, or several separated by ',' (stereo_calib writes intrinsics.yml and
// extrinsics.yml), with cv::FileStorage (YAML/XML/JSON). Keys: K1|M1, D1, K2|M2, D2, R, T and
// optionally image_size|imageSize ([w, h]) or image_width + image_height. false with err (naming
// the file, and the line for a parse error) for anything unusable: a file over 1 MiB, a matrix
// declaring more than 64 elements, a number that is not finite, an image size that is not whole
// pixels in 1..65535 ([0, 0] = not stated).
bool read_calibration(const std::string& paths, StereoCalibration& out, std::string& err);
bool write_calibration(const std::string& path, const StereoCalibration& c, std::string& err);

// The rectified pair: both cameras rotated (R1, R2: raw camera -> rectified camera) to share
// one orientation with the baseline along +x; P1 = [f 0 cx 0; 0 f cy 0; 0 0 1 0],
// P2 = P1 with P2[0][3] = -f * baseline. f = the smaller of the two fy; (cx, cy) = image centre.
struct Rectification {
  std::array<double, 9> R1{}, R2{};
  double focal_px = 0;
  double cx_px = 0;
  double cy_px = 0;
  double baseline = 0;  // |T|, calibration units (mm)
};
bool compute_rectification(const StereoCalibration& c, Rectification& out, std::string& err);

// Lens model helpers (OpenCV's): normalised undistorted (x, y) -> distorted, and the inverse
// by fixed-point iteration.
void distort_point(const std::array<double, 8>& D, double x, double y, double& xd, double& yd);
void undistort_point(const std::array<double, 8>& D, double xd, double yd, double& x, double& y);

// A per-pixel bilinear lookup: output pixel i samples the source at (x + wx/256, y + wy/256).
// Built at configuration time (allocates); applied per frame without allocation.
class RemapTable {
 public:
  struct Entry {
    std::int16_t x_px;   // top-left neighbour; x_px = -1: outside the source, output 0
    std::int16_t y_px;
    std::uint16_t wx_q8;  // 0..256
    std::uint16_t wy_q8;
  };
  // map(u, v) -> (sx, sy) source coordinates, or false when the point does not exist.
  template <typename Fn>
  void build(int width, int height, int src_width, int src_height, Fn&& map);
  // Applies to `channels`-channel 8-bit images (source src_width x src_height). No allocation.
  void apply(const std::uint8_t* src, std::size_t src_stride, std::uint8_t* dst, std::size_t dst_stride,
             int channels) const;
  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return entries_.empty(); }
  // The source coordinates output pixel (u, v) samples; false when it has none.
  bool source(int u, int v, double& sx, double& sy) const {
    const Entry& e = entries_[static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u)];
    if (e.x_px < 0) return false;
    sx = e.x_px + e.wx_q8 / 256.0;
    sy = e.y_px + e.wy_q8 / 256.0;
    return true;
  }
  // Fraction of output pixels that have a source pixel.
  double valid_fraction() const;

 private:
  void set(int i, double sx, double sy, bool ok);
  int width_ = 0, height_ = 0, src_width_ = 0, src_height_ = 0;
  std::vector<Entry> entries_;
};

template <typename Fn>
void RemapTable::build(int width, int height, int src_width, int src_height, Fn&& map) {
  width_ = width;
  height_ = height;
  src_width_ = src_width;
  src_height_ = src_height;
  entries_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), Entry{-1, -1, 0, 0});
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      double sx = 0, sy = 0;
      const bool ok = map(static_cast<double>(u), static_cast<double>(v), sx, sy);
      set(v * width + u, sx, sy, ok);
    }
  }
}

// Maps for rectifying camera `which` (0 = left/1, 1 = right/2): rectified pixel -> raw pixel.
void build_rectify_map(const StereoCalibration& c, const Rectification& r, int which, RemapTable& out);
// The inverse, for simulating a raw camera from a rectified source whose pinhole geometry is
// (f_px, cx_px, cy_px): raw pixel -> rectified source pixel.
void build_distort_map(const StereoCalibration& c, const Rectification& r, int which, double f_px, double cx_px,
                       double cy_px, RemapTable& out);

}  // namespace hc::drivers
