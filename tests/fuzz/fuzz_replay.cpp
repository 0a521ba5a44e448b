// tests/fuzz/fuzz_replay.cpp — arbitrary replay directories: calib.ini text, truth/*.csv, and whole one-frame recordings played by ReplayCamera.
// Input: byte 0: bits 0-1 the mode (3 = 0), bits 2-3 the frame extension, bit 5 gray8, bit 6
// realtime, bit 7 loop; then
//   mode 0: calib.ini text (parse_calib_text);
//   mode 1: the same text as truth/tracks.csv, events.csv and zones.csv;
//   mode 2: [u16 LE calib length][calib.ini][u16 LE left length][left/000000.EXT][right/000000.EXT]
//           (EXT .png, .pgm or .ppm), opened and grabbed three times by ReplayCamera (raw Bayer
//           frames included) into buffers of exactly the size its info() gives.
// Invariants: errors come back as "FILE:LINE: why" / "FILE: why" (or last_error()), a parsed
// calib.ini has a usable geometry (finite, positive focal length and baseline, width and height
// >= 1, fps 0 or >= 0.001), and the camera never writes outside the frame buffers.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "fake/fake_backends.hpp"
#include "replay/replay_camera.hpp"
#include "replay/replay_truth.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_replay: %s %s\n", what, detail.c_str());
  std::abort();
}

const std::string& dir() {
  static const std::string d = [] {
    const std::string p = "/tmp/fuzz_replay." + std::to_string(::getpid());
    for (const char* sub : {"", "/left", "/right", "/truth"}) ::mkdir((p + sub).c_str(), 0755);
    return p;
  }();
  return d;
}

void put(const std::string& path, const std::uint8_t* p, std::size_t n) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) fail("cannot write", path);
  if (n) std::fwrite(p, 1, n, f);
  std::fclose(f);
}

void check_prefixed(const std::string& err, const std::string& origin) {
  if (err.size() <= origin.size() + 2 || err.compare(0, origin.size() + 1, origin + ":") != 0)
    fail("error without its file:", err);
}

void check_calib(const hc::drivers::ReplayCalib& c) {
  const auto& i = c.info;
  if (i.width < 1 || i.height < 1 || !std::isfinite(i.focal_px) || !(i.focal_px > 0) || !std::isfinite(i.baseline_mm) ||
      !(i.baseline_mm > 0) || !(i.fps == 0 || i.fps >= 0.001) || !std::isfinite(i.cx_px) || !std::isfinite(i.cy_px))
    fail("calib.ini accepted with an unusable geometry");
  if (!c.bayer.empty() && c.bayer != "RGGB" && c.bayer != "BGGR" && c.bayer != "GRBG" && c.bayer != "GBRG")
    fail("calib.ini accepted with a bad bayer pattern:", c.bayer);
}

std::uint16_t le16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t opt = data[0];
  const std::string& d = dir();
  ++data;
  --size;
  const int mode = (opt & 3) % 3;

  if (mode == 0) {
    hc::drivers::ReplayCalib c;
    std::string err;
    if (hc::drivers::parse_calib_text(std::string(reinterpret_cast<const char*>(data), size), "calib.ini", c, err))
      check_calib(c);
    else
      check_prefixed(err, "calib.ini");
    return 0;
  }

  if (mode == 1) {
    for (const char* name : {"tracks.csv", "events.csv", "zones.csv"}) put(d + "/truth/" + name, data, size);
    std::string err;
    std::vector<hc::drivers::TruthTrack> t;
    if (!hc::drivers::read_truth_tracks(d, t, err)) check_prefixed(err, d + "/truth/tracks.csv");
    std::vector<hc::drivers::TruthEvent> e;
    if (!hc::drivers::read_truth_events(d, e, err)) check_prefixed(err, d + "/truth/events.csv");
    std::vector<hc::drivers::TruthZone> z;
    if (!hc::drivers::read_truth_zones(d, z, err)) check_prefixed(err, d + "/truth/zones.csv");
    return 0;
  }

  // mode 2: a one-frame recording.
  if (size < 4) return 0;
  const std::size_t calib_len = le16(data);
  if (2 + calib_len + 2 > size) return 0;
  const std::uint8_t* calib = data + 2;
  const std::size_t left_len = le16(calib + calib_len);
  const std::uint8_t* left = calib + calib_len + 2;
  if (left + left_len > data + size) return 0;
  const std::uint8_t* right = left + left_len;
  const std::size_t right_len = static_cast<std::size_t>(data + size - right);
  static const char* const kExt[3] = {".png", ".pgm", ".ppm"};
  const char* ext = kExt[((opt >> 2) & 3) % 3];
  for (const char* e : kExt) {
    ::unlink((d + "/left/000000" + e).c_str());
    ::unlink((d + "/right/000000" + e).c_str());
  }
  put(d + "/calib.ini", calib, calib_len);
  put(d + "/left/000000" + ext, left, left_len);
  put(d + "/right/000000" + ext, right, right_len);

  const hc::hal::PixelFormat format = (opt & 0x20) ? hc::hal::PixelFormat::gray8 : hc::hal::PixelFormat::rgb8;
  hc::drivers::FakeClock clock;
  hc::drivers::ReplayCamera cam(d, (opt & 0x40) != 0, (opt & 0x80) != 0, format, clock);
  if (cam.open() != hc::hal::Status::ok) {
    if (cam.last_error().empty()) fail("open failed without a message");
    return 0;
  }
  check_calib(cam.calib());
  hc::hal::CameraInfo info;
  if (cam.info(info) != hc::hal::Status::ok) fail("info() failed after open()");
  const std::uint32_t bpp = hc::hal::bytes_per_pixel(info.format);
  const std::size_t bytes = static_cast<std::size_t>(info.width) * info.height * bpp;
  if (bytes > (1u << 22)) return 0;  // a legitimately huge frame: not this harness's business
  auto l = std::make_unique<std::uint8_t[]>(bytes);
  auto r = std::make_unique<std::uint8_t[]>(bytes);
  hc::hal::StereoFrame f;
  f.left = {l.get(), static_cast<std::uint32_t>(bytes), info.width, info.height, info.width * bpp, info.format};
  f.right = {r.get(), static_cast<std::uint32_t>(bytes), info.width, info.height, info.width * bpp, info.format};
  for (int i = 0; i < 3; ++i) {
    const hc::hal::Status s = cam.grab(f, 100);
    if (s == hc::hal::Status::ok) {
      if (f.left.width != info.width || f.left.height != info.height || f.right.width != info.width)
        fail("grab() reported another size than info()");
    } else if (s == hc::hal::Status::bad_format) {
      if (cam.last_error().empty()) fail("grab failed without a message");
    } else if (s != hc::hal::Status::end_of_stream && s != hc::hal::Status::timeout) {
      fail("unexpected grab status:", hc::hal::to_string(s));
    }
  }
  return 0;
}
