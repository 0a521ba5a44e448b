// drivers/replay/replay_truth.cpp — parsers for calib.ini and the truth/ CSV and PGM files of a replay directory.
#include "replay/replay_truth.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/ini_lines.hpp"
#include "imageio/image_io.hpp"
#include "replay/replay_writer.hpp"

namespace hc::drivers {
namespace {

bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// A finite number: strtod also takes "nan" and "inf", and NaN passes every range check.
bool to_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0' && std::isfinite(v);
}

bool to_long(const std::string& s, long long& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtoll(s.c_str(), &end, 10);
  return end != nullptr && *end == '\0';
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      f.push_back(trim(cur));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  f.push_back(trim(cur));
  return f;
}

// Calls row(fields, lineno) for each data row after checking the header. false on any failure.
template <typename Row>
bool read_csv(const std::string& path, const char* header, std::size_t nfields, std::string& err, Row&& row) {
  std::ifstream in(path);
  if (!in) {
    err = path + ": cannot open";
    return false;
  }
  std::string line;
  if (!std::getline(in, line) || trim(line) != header) {
    err = path + ":1: header must be exactly '" + header + "'";
    return false;
  }
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty()) continue;
    auto f = split_csv(line);
    if (f.size() != nfields) {
      err = path + ":" + std::to_string(lineno) + ": expected " + std::to_string(nfields) + " fields";
      return false;
    }
    std::string why;
    if (!row(f, why)) {
      err = path + ":" + std::to_string(lineno) + ": " + why;
      return false;
    }
  }
  return true;
}

}  // namespace

bool parse_calib_text(const std::string& text, const std::string& origin, ReplayCalib& out, std::string& err) {
  out = ReplayCalib{};
  unsigned seen = 0;
  const char* required[] = {"width", "height", "focal_px", "cx", "cy", "baseline_mm"};
  const bool ok = for_each_ini_line(text, origin, err, [&](const std::string& key, const std::string& val,
                                                           std::string& why) {
    if (key == "bayer") {
      if (val != "RGGB" && val != "BGGR" && val != "GRBG" && val != "GBRG" && !val.empty()) {
        why = "bayer must be RGGB, BGGR, GRBG or GBRG";
        return false;
      }
      out.bayer = val;
      return true;
    }
    double v = 0;
    const bool known = key == "width" || key == "height" || key == "focal_px" || key == "cx" || key == "cy" ||
                       key == "baseline_mm" || key == "fps";
    if (!known) return true;
    if (!to_double(val, v)) {
      why = key + ": not a number";
      return false;
    }
    for (unsigned i = 0; i < 6; ++i)
      if (key == required[i]) seen |= 1u << i;
    if (key == "width" || key == "height") {
      if (v < 1 || v > 65535 || v != static_cast<double>(static_cast<long>(v))) {
        why = key + ": must be a whole number of pixels";
        return false;
      }
      (key == "width" ? out.info.width : out.info.height) = static_cast<std::uint16_t>(v);
    } else if (key == "focal_px") {
      out.info.focal_px = v;
    } else if (key == "cx") {
      out.info.cx_px = v;
    } else if (key == "cy") {
      out.info.cy_px = v;
    } else if (key == "baseline_mm") {
      out.info.baseline_mm = v;
    } else {
      out.info.fps = v;
    }
    return true;
  });
  if (!ok) return false;
  for (unsigned i = 0; i < 6; ++i)
    if ((seen & (1u << i)) == 0) {
      err = origin + ": missing key " + required[i];
      return false;
    }
  // fps 0 = unknown; a positive fps below 0.001 overflows ReplayCamera's frame times (frame * 1e6 / fps us).
  if (out.info.focal_px <= 0 || out.info.baseline_mm <= 0 || (out.info.fps != 0 && out.info.fps < 0.001)) {
    err = origin + ": focal_px and baseline_mm must be > 0, fps 0 (unknown) or >= 0.001";
    return false;
  }
  out.info.format = hal::PixelFormat::rgb8;
  return true;
}

bool read_calib(const std::string& dir, ReplayCalib& out, std::string& err) {
  const std::string path = dir + "/calib.ini";
  std::ifstream in(path);
  if (!in) {
    err = path + ": cannot open (not a replay directory?)";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_calib_text(ss.str(), path, out, err);
}

std::uint32_t count_replay_frames(const std::string& dir, std::string& ext_out) {
  ext_out.clear();
  for (const char* ext : {".png", ".ppm", ".pgm"})
    if (file_exists(dir + "/left/000000" + ext)) {
      ext_out = ext;
      break;
    }
  if (ext_out.empty()) return 0;
  std::uint32_t n = 0;
  while (n < 999999u) {
    const std::string stem = replay_frame_name(n) + ext_out;
    if (!file_exists(dir + "/left/" + stem) || !file_exists(dir + "/right/" + stem)) break;
    ++n;
  }
  return n;
}

bool read_truth_tracks(const std::string& dir, std::vector<TruthTrack>& out, std::string& err) {
  out.clear();
  return read_csv(dir + "/truth/tracks.csv", kTracksHeader, 11, err, [&](const std::vector<std::string>& f, std::string& why) {
    TruthTrack t;
    long long fr = 0, id = 0, bx = 0, by = 0, bw = 0, bh = 0;
    if (!to_long(f[0], fr) || fr < 0 || !to_long(f[1], id) || !to_double(f[2], t.x_mm) || !to_double(f[3], t.y_mm) ||
        !to_double(f[4], t.z_mm) || !to_double(f[5], t.u) || !to_double(f[6], t.v) || !to_long(f[7], bx) ||
        !to_long(f[8], by) || !to_long(f[9], bw) || !to_long(f[10], bh)) {
      why = "malformed number";
      return false;
    }
    // Boxes and ids within what an image and the id images can hold (the scorers add box origin and
    // size in int): a bigger one is a broken file, not a person.
    constexpr long long kMaxBox = 1000000;
    if (fr > 0xFFFFFFFFLL || id < 0 || id > 0x7FFFFFFFLL || bx < -kMaxBox || bx > kMaxBox || by < -kMaxBox ||
        by > kMaxBox || bw < 0 || bw > kMaxBox || bh < 0 || bh > kMaxBox) {
      why = "frame, id or box out of range";
      return false;
    }
    t.frame = static_cast<std::uint32_t>(fr);
    t.id = static_cast<std::int32_t>(id);
    t.bbox_x = static_cast<std::int32_t>(bx);
    t.bbox_y = static_cast<std::int32_t>(by);
    t.bbox_w = static_cast<std::int32_t>(bw);
    t.bbox_h = static_cast<std::int32_t>(bh);
    out.push_back(t);
    return true;
  });
}

bool read_truth_events(const std::string& dir, std::vector<TruthEvent>& out, std::string& err) {
  out.clear();
  return read_csv(dir + "/truth/events.csv", kEventsHeader, 4, err, [&](const std::vector<std::string>& f, std::string& why) {
    TruthEvent e;
    long long fr = 0, id = 0;
    if (!to_long(f[0], fr) || fr < 0 || !to_long(f[1], id)) {
      why = "malformed number";
      return false;
    }
    if (f[3] != "in" && f[3] != "out") {
      why = "direction must be in or out";
      return false;
    }
    if (f[2].empty()) {
      why = "empty line name";
      return false;
    }
    e.frame = static_cast<std::uint32_t>(fr);
    e.id = static_cast<std::int32_t>(id);
    e.line = f[2];
    e.in = f[3] == "in";
    out.push_back(e);
    return true;
  });
}

bool read_truth_zones(const std::string& dir, std::vector<TruthZone>& out, std::string& err) {
  out.clear();
  return read_csv(dir + "/truth/zones.csv", kZonesHeader, 3, err, [&](const std::vector<std::string>& f, std::string& why) {
    TruthZone z;
    long long fr = 0, occ = 0;
    if (!to_long(f[0], fr) || fr < 0 || !to_long(f[2], occ) || occ < 0 || f[1].empty()) {
      why = "malformed row";
      return false;
    }
    z.frame = static_cast<std::uint32_t>(fr);
    z.zone = f[1];
    z.occupancy = static_cast<std::int32_t>(occ);
    out.push_back(z);
    return true;
  });
}

namespace {
bool read_truth_pgm16(const std::string& path, int& width, int& height, std::vector<std::uint16_t>& out, std::string& err) {
  Image img;
  if (!read_image(path, img, err)) return false;
  if (img.channels != 1 || img.bits != 16) {
    err = path + ": expected a 16-bit grey PGM";
    return false;
  }
  width = img.width;
  height = img.height;
  out = std::move(img.pixels16);
  return true;
}
}  // namespace

bool read_truth_disparity(const std::string& dir, std::uint32_t frame, int& width, int& height,
                          std::vector<std::uint16_t>& disparity_q4, std::string& err) {
  return read_truth_pgm16(dir + "/truth/disparity/" + replay_frame_name(frame) + ".pgm", width, height, disparity_q4, err);
}

bool read_truth_ids(const std::string& dir, std::uint32_t frame, int& width, int& height,
                    std::vector<std::uint16_t>& ids, std::string& err) {
  return read_truth_pgm16(dir + "/truth/ids/" + replay_frame_name(frame) + ".pgm", width, height, ids, err);
}

bool read_truth_shadow(const std::string& dir, std::uint32_t frame, int& width, int& height,
                       std::vector<std::uint8_t>& labels, std::string& err) {
  Image img;
  const std::string path = dir + "/truth/shadow/" + replay_frame_name(frame) + ".pgm";
  if (!read_image(path, img, err)) return false;
  if (img.channels != 1 || img.bits != 8) {
    err = path + ": expected an 8-bit grey PGM";
    return false;
  }
  width = img.width;
  height = img.height;
  labels = std::move(img.pixels8);
  return true;
}

}  // namespace hc::drivers
