// app/commands/oracle_candidates.cpp — truth rows to fw::Measurement, with seeded Gaussian noise.
#include "commands/oracle_candidates.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

namespace hc::app {

namespace {
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double unit(std::uint64_t& s) {  // (0, 1)
  s = mix(s);
  return (static_cast<double>(s >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}
double gauss(std::uint64_t& s) {  // Box-Muller
  const double a = unit(s), b = unit(s);
  return std::sqrt(-2.0 * std::log(a)) * std::cos(6.283185307179586 * b);
}
}  // namespace

int oracle_candidates(const std::vector<const drivers::TruthTrack*>& people, const std::vector<std::uint16_t>* ids,
                      int iw, int ih, const fw::StereoGeometry& geo, double focal_px, double baseline_mm,
                      const OracleParams& op, std::uint32_t frame, fw::Measurement* out, int capacity) {
  int n = 0;
  const bool have_ids = ids != nullptr && ids->size() == static_cast<std::size_t>(iw) * static_cast<std::size_t>(ih);
  for (const drivers::TruthTrack* tp : people) {
    if (n >= capacity) break;
    const drivers::TruthTrack& t = *tp;
    if (t.z_mm <= 0 || t.u < 0 || t.v < 0 || t.u >= iw || t.v >= ih || t.bbox_w <= 0 || t.bbox_h <= 0) continue;
    long shown = static_cast<long>(t.bbox_w) * t.bbox_h;
    if (have_ids) {
      shown = 0;
      for (int y = std::max(0, t.bbox_y); y < std::min(ih, t.bbox_y + t.bbox_h); ++y)
        for (int x = std::max(0, t.bbox_x); x < std::min(iw, t.bbox_x + t.bbox_w); ++x)
          shown += (*ids)[static_cast<std::size_t>(y) * iw + x] == static_cast<std::uint16_t>(t.id);
      if (static_cast<double>(shown) < op.min_visible * t.bbox_w * t.bbox_h) continue;
    }
    std::uint64_t s = mix(op.seed ^ mix((static_cast<std::uint64_t>(frame) << 32) ^ static_cast<std::uint32_t>(t.id)));
    const double d_px = baseline_mm * focal_px / t.z_mm + op.sigma_d_px * gauss(s);
    const double u = t.u + op.sigma_uv_px * gauss(s), v = t.v + op.sigma_uv_px * gauss(s);
    if (d_px <= 0.05) continue;
    fw::Measurement& m = out[n];
    m = fw::Measurement{};
    m.u_q4 = static_cast<std::int32_t>(std::lround(u * 16));
    m.v_q4 = static_cast<std::int32_t>(std::lround(v * 16));
    m.d_q8 = static_cast<std::int32_t>(std::lround(d_px * 256));
    if (!fw::measure_point_q8(geo, m.u_q4, m.v_q4, m.d_q8, m.x_mm, m.y_mm, m.z_mm)) continue;
    m.width_mm = fw::pixels_to_mm_q8(geo, t.bbox_w, m.d_q8);
    m.height_mm = fw::pixels_to_mm_q8(geo, t.bbox_h, m.d_q8);
    std::int32_t tx = 0, tz = 0;  // the box's top row at the candidate's depth (the head)
    fw::measure_point_q8(geo, m.u_q4, t.bbox_y * 16, m.d_q8, tx, m.top_y_mm, tz);
    m.n_px = static_cast<std::int32_t>(shown);
    m.min_u = static_cast<std::int16_t>(std::clamp(t.bbox_x, 0, iw - 1));
    m.min_v = static_cast<std::int16_t>(std::clamp(t.bbox_y, 0, ih - 1));
    m.max_u = static_cast<std::int16_t>(std::clamp(t.bbox_x + t.bbox_w - 1, 0, iw - 1));
    m.max_v = static_cast<std::int16_t>(std::clamp(t.bbox_y + t.bbox_h - 1, 0, ih - 1));
    ++n;
  }
  return n;
}

bool parse_oracle_arg(const std::string& v, OracleParams& op) {
  char* end = nullptr;
  op.sigma_d_px = std::strtod(v.c_str(), &end);
  if (end == v.c_str()) return false;
  if (*end == ',') {
    const char* b = end + 1;
    op.sigma_uv_px = std::strtod(b, &end);
    if (end == b) return false;
  }
  return *end == '\0' && op.sigma_d_px >= 0 && op.sigma_uv_px >= 0 && std::isfinite(op.sigma_d_px) &&
         std::isfinite(op.sigma_uv_px);
}

bool use_oracle_candidates(ReplayOptions& o, const OracleParams& op, std::string& err) {
  struct Source {
    std::vector<drivers::TruthTrack> rows;
    std::map<std::uint32_t, std::vector<const drivers::TruthTrack*>> by_frame;
    std::vector<std::uint16_t> ids;
  };
  auto src = std::make_shared<Source>();
  if (!drivers::read_truth_tracks(o.dir, src->rows, err)) return false;
  for (const auto& t : src->rows) src->by_frame[t.frame].push_back(&t);
  const bool ids_dir = std::filesystem::is_directory(o.dir + "/truth/ids");
  const std::string dir = o.dir;
  o.candidates = [src, ids_dir, dir, op](std::uint32_t frame, const fw::Pipeline& pipe, fw::Measurement* out,
                                         int capacity) {
    const auto it = src->by_frame.find(frame);
    if (it == src->by_frame.end()) return 0;
    int iw = 0, ih = 0;
    std::string e;
    const fw::PipelineConfig& c = pipe.config();
    const bool have = ids_dir && drivers::read_truth_ids(dir, frame, iw, ih, src->ids, e) && iw == c.width && ih == c.height;
    return oracle_candidates(it->second, have ? &src->ids : nullptr, c.width, c.height, pipe.geometry(), c.focal_px,
                             c.baseline_mm, op, frame, out, capacity);
  };
  return true;
}

}  // namespace hc::app
