// tests/fuzz/fuzz_calibration.cpp — arbitrary camera.calibration files (cv::FileStorage YAML/XML/JSON) through drivers::read_calibration.
// Input: [mode][file ...]. mode bits 0-1 pick the file name's extension (.yml, .yaml, .xml,
// .json; OpenCV picks the parser by the content, the name only matters for .gz, not used); bit 2:
// two files, as stereo_calib writes them (intrinsics, extrinsics): then [u16 LE length of the
// first][first][second], passed as "a,b". Invariants: read_calibration returns (no crash, no
// exception, no absurd allocation: libFuzzer's malloc limit); false comes with an error that names
// the file; true only for a usable calibration: every number finite, the image size 0 (not
// stated) or within 1..65535 on both sides.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rectify/rectify.hpp"

namespace {

std::string temp_dir() {
  static const std::string d = [] {
    const char* t = std::getenv("TMPDIR");
    return std::string(t && *t ? t : "/tmp") + "/hc_fuzz_calib_" + std::to_string(::getpid());
  }();
  return d;
}

bool put(const std::string& path, const std::uint8_t* p, std::size_t n) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(p, 1, n, f) == n;
  return std::fclose(f) == 0 && ok;
}

template <std::size_t N>
bool finite(const std::array<double, N>& a) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[4] = {".yml", ".yaml", ".xml", ".json"};
  const std::uint8_t mode = data[0];
  const std::string base = temp_dir() + kExt[mode & 3];
  std::string paths;
  if (mode & 4) {
    if (size < 3) return 0;
    const std::size_t n1 = std::min<std::size_t>(data[1] | (data[2] << 8), size - 3);
    const std::string a = temp_dir() + "_intrinsics" + kExt[mode & 3], b = temp_dir() + "_extrinsics" + kExt[mode & 3];
    if (!put(a, data + 3, n1) || !put(b, data + 3 + n1, size - 3 - n1)) std::abort();
    paths = a + "," + b;
  } else {
    if (!put(base, data + 1, size - 1)) std::abort();
    paths = base;
  }

  hc::drivers::StereoCalibration c;
  std::string err;
  if (!hc::drivers::read_calibration(paths, c, err)) {
    if (err.find(temp_dir()) == std::string::npos) {  // every file name starts with it
      std::fprintf(stderr, "fuzz_calibration: an error that does not name the file: '%s'\n", err.c_str());
      std::abort();
    }
    return 0;
  }
  if (!finite(c.K1) || !finite(c.K2) || !finite(c.D1) || !finite(c.D2) || !finite(c.R) || !finite(c.T)) {
    std::fprintf(stderr, "fuzz_calibration: accepted a calibration with a non-finite number\n");
    std::abort();
  }
  const bool no_size = c.width == 0 && c.height == 0;
  const bool size_ok = c.width >= 1 && c.width <= 65535 && c.height >= 1 && c.height <= 65535;
  if (!no_size && !size_ok) {
    std::fprintf(stderr, "fuzz_calibration: accepted an image size of %d x %d\n", c.width, c.height);
    std::abort();
  }
  return 0;
}
