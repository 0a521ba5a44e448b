// tests/cross/pipeline_hash.cpp — per-frame hashes of a simulated scenario through the firmware pipeline, for diffing builds (ci/arm_check.sh).
// Usage: pipeline_hash SCENARIO.ini WIDTH HEIGHT FRAMES SEED   (SEED 0 = the scenario's own seed)
// One line per frame: frame, FNV-1a 64 of the rendered input pair, of the disparity (Q4) and of the
// left labels, diagnostics, tracks (id, confirmed, position mm, disparity), crossings and zone
// occupancy; then the totals per line. Standalone: firmware/ and drivers/sim/ only, no OS calls.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "firmware/pipeline.hpp"
#include "hal/clock.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_camera.hpp"

namespace {

using hc::drivers::sim::Scenario;
using hc::drivers::sim::SimCamera;

// The scene steps 1/fps per frame whatever the clock says; this one only moves when told to.
class FakeClock final : public hc::hal::Clock {
 public:
  std::uint64_t now_us() const override { return t_us; }
  void sleep_us(std::uint64_t d) override { t_us += d; }
  std::int32_t local_seconds_of_day() const override { return -1; }
  std::uint64_t t_us = 0;
};

struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void byte(std::uint8_t b) { h = (h ^ b) * 0x100000001b3ull; }
  void u16(std::uint16_t v) { byte(static_cast<std::uint8_t>(v & 0xFF)), byte(static_cast<std::uint8_t>(v >> 8)); }
};

template <typename T>
std::uint64_t hash_view(const hc::fw::ImageView<const T>& v) {
  Fnv f;
  if (!v.valid()) return 0;
  for (int y = 0; y < v.height; ++y) {
    const T* r = v.row(y);
    for (int i = 0; i < v.width * v.channels; ++i) {
      if constexpr (sizeof(T) == 1) f.byte(r[i]); else f.u16(r[i]);
    }
  }
  return f.h;
}

hc::fw::Vec3Mm to_mm(const double p[3]) {
  return {static_cast<std::int32_t>(std::lround(p[0])), static_cast<std::int32_t>(std::lround(p[1])),
          static_cast<std::int32_t>(std::lround(p[2]))};
}

void copy_name(const char* src, char (&dst)[hc::fw::kNameCapacity]) {
  std::strncpy(dst, src, sizeof dst - 1);
  dst[sizeof dst - 1] = '\0';
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: pipeline_hash SCENARIO.ini WIDTH HEIGHT FRAMES SEED\n");
    return 2;
  }
  Scenario sc;
  std::string err;
  if (!hc::drivers::sim::load_scenario(argv[1], sc, err)) {
    std::fprintf(stderr, "pipeline_hash: %s\n", err.c_str());
    return 1;
  }
  const int width = std::atoi(argv[2]), height = std::atoi(argv[3]);
  const long frames = std::atol(argv[4]);
  const std::uint64_t seed = std::strtoull(argv[5], nullptr, 10);
  if (width <= 0 || height <= 0 || frames <= 0) {
    std::fprintf(stderr, "pipeline_hash: WIDTH, HEIGHT and FRAMES must be positive\n");
    return 2;
  }
  // CameraInfo as `headcount sim` makes it (app/commands/cmd_sim.cpp), at the requested size.
  hc::hal::CameraInfo info;
  info.width = static_cast<std::uint16_t>(width);
  info.height = static_cast<std::uint16_t>(height);
  info.format = hc::hal::PixelFormat::rgb8;
  info.focal_px = sc.focal_px > 0 ? sc.focal_px : 513.5 * width / 640.0;
  info.cx_px = sc.cx >= 0 ? sc.cx : (width - 1) / 2.0;
  info.cy_px = sc.cy >= 0 ? sc.cy : (height - 1) / 2.0;
  info.baseline_mm = sc.baseline_mm;
  info.fps = sc.fps;
  sc.width = width;
  sc.height = height;
  sc.frames = 0;  // this tool decides the count
  FakeClock clock;
  SimCamera cam(sc, info, seed, false, clock);
  cam.set_paced(false);
  if (cam.open() != hc::hal::Status::ok) {
    std::fprintf(stderr, "pipeline_hash: %s\n", cam.last_error().c_str());
    return 1;
  }
  const hc::drivers::sim::Scene& scene = *cam.scene();

  // PipelineConfig as app/pipeline_config.cpp + keys_tracking.cpp fill it; stage parameters at their defaults.
  auto cfg = std::make_unique<hc::fw::PipelineConfig>();
  cfg->width = info.width;
  cfg->height = info.height;
  cfg->channels = static_cast<int>(hc::hal::bytes_per_pixel(info.format));
  cfg->focal_px = info.focal_px;
  cfg->cx_px = info.cx_px;
  cfg->cy_px = info.cy_px;
  cfg->baseline_mm = info.baseline_mm;
  cfg->fps = info.fps > 0 ? info.fps : 30;
  for (int i = 0; i < scene.line_count() && cfg->n_lines < hc::cap::kMaxLines; ++i) {
    hc::fw::CountLineDef& l = cfg->lines[cfg->n_lines++];
    const auto& g = scene.line(i);
    copy_name(scene.line_name(i), l.name);
    l.p0 = to_mm(g.p0);
    l.p1 = to_mm(g.p1);
    l.in_side = to_mm(g.in_side);
    l.hysteresis_mm = g.hysteresis_mm;
    l.min_height_mm = g.min_height_mm;
  }
  for (int i = 0; i < scene.zone_count() && cfg->n_zones < hc::cap::kMaxZones; ++i) {
    hc::fw::ZoneDef& z = cfg->zones[cfg->n_zones++];
    copy_name(scene.zone_name(i), z.name);
    z.min = to_mm(scene.zone(i).min);
    z.max = to_mm(scene.zone(i).max);
  }
  hc::fw::Pipeline pipe;
  const hc::fw::PipelineStatus st = pipe.init(*cfg);
  if (st != hc::fw::PipelineStatus::ok) {
    std::fprintf(stderr, "pipeline_hash: Pipeline::init failed (status %d)\n", static_cast<int>(st));
    return 1;
  }
  std::printf("# %s %dx%d f=%.4f cx=%.2f cy=%.2f b=%.1f fps=%.1f lines=%d zones=%d frames=%ld seed=%llu\n",
              sc.name.c_str(), width, height, info.focal_px, info.cx_px, info.cy_px, info.baseline_mm, info.fps,
              cfg->n_lines, cfg->n_zones, frames, static_cast<unsigned long long>(seed));

  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  std::vector<std::uint8_t> lbuf(stride * static_cast<std::size_t>(height)), rbuf(lbuf.size());
  hc::hal::StereoFrame frame;
  frame.left = hc::hal::ImageBuffer{lbuf.data(), static_cast<std::uint32_t>(lbuf.size()), info.width, info.height,
                                    static_cast<std::uint32_t>(stride), hc::hal::PixelFormat::rgb8};
  frame.right = frame.left;
  frame.right.data = rbuf.data();
  auto out = std::make_unique<hc::fw::PipelineOutput>();
  std::vector<unsigned> in_total(static_cast<std::size_t>(cfg->n_lines)), out_total(in_total.size());
  auto tally = [&](const hc::fw::PipelineOutput& o) {
    for (int e = 0; e < o.n_events; ++e) {
      const auto& ev = o.events[e];
      if (ev.line >= cfg->n_lines) continue;
      (ev.direction == hc::fw::Direction::in ? in_total : out_total)[ev.line]++;
      std::printf(" e%u:%s:%u", ev.line, ev.direction == hc::fw::Direction::in ? "in" : "out", ev.track_id);
    }
  };
  const auto period_us = static_cast<std::uint64_t>(1e6 / cfg->fps);
  for (long i = 0; i < frames; ++i) {
    clock.t_us = static_cast<std::uint64_t>(i) * period_us;
    const hc::hal::Status s = cam.grab(frame, 1000);
    if (s != hc::hal::Status::ok) {
      std::fprintf(stderr, "pipeline_hash: frame %ld: grab failed (%d)\n", i, static_cast<int>(s));
      return 1;
    }
    const hc::fw::ImageView<const std::uint8_t> lv{lbuf.data(), width, height, static_cast<int>(stride), 3};
    const hc::fw::ImageView<const std::uint8_t> rv{rbuf.data(), width, height, static_cast<int>(stride), 3};
    hc::fw::FrameIn in{lv, rv, frame.timestamp_us};
    pipe.step(in, *out);
    const hc::fw::PipelineDiagnostics d = pipe.diagnostics();
    std::printf("%ld in=%016llx,%016llx disp=%016llx lab=%016llx fg=%u learn=%d reg=%d meas=%d people=%d tracks=%d",
                i, static_cast<unsigned long long>(hash_view(lv)), static_cast<unsigned long long>(hash_view(rv)),
                static_cast<unsigned long long>(hash_view(pipe.disparity_q4())),
                static_cast<unsigned long long>(hash_view(pipe.labels_left())), out->foreground_px,
                out->background_learning ? 1 : 0, d.regions, d.measurements, out->people_tracked, out->n_tracks);
    for (int t = 0; t < out->n_tracks; ++t) {
      const hc::fw::TrackReport& r = out->tracks[t];
      std::printf(" %u%s:%d,%d,%d/%d", r.id, r.confirmed ? "" : "?", r.pos.x_mm, r.pos.y_mm, r.pos.z_mm, r.disparity_q4);
    }
    tally(*out);
    for (int z = 0; z < out->n_zones; ++z) std::printf(" z%d=%u", z, out->zone_occupancy[z]);
    std::printf("\n");
  }
  pipe.finish(*out);
  std::printf("finish");
  tally(*out);
  std::printf("\n");
  for (int l = 0; l < cfg->n_lines; ++l)
    std::printf("total %s in=%u out=%u\n", cfg->lines[l].name, in_total[static_cast<std::size_t>(l)],
                out_total[static_cast<std::size_t>(l)]);
  const hc::fw::PipelineDiagnostics d = pipe.diagnostics();
  std::printf("diag handovers=%u reidentified=%u pending_dropped=%u ghost=%u vacated=%u table_full=%u ambiguous=%u bad_cov=%u\n",
              d.handovers, d.reidentified, d.pending_dropped, d.ghost_regions, d.vacated_places, d.track_table_full,
              d.ambiguous_updates, d.bad_covariance);
  return 0;
}
