// app/commands/cmd_replay.cpp — `headcount replay DIR`: the whole pipeline on a replay directory; tracks, counts, or --bench figures.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "commands/oracle_candidates.hpp"
#include "commands/replay_run.hpp"
#include "config/config.hpp"
#include "imageio/image_io.hpp"
#include "linux/linux_clock.hpp"
#include "replay/replay_camera.hpp"
#include "replay/replay_writer.hpp"

namespace hc::app {

static const char kReplayHelp[] =
    "usage: headcount replay DIR [--config FILE] [--set key=value ...] --tracks OUT.csv --counts OUT.json\n"
    "                            [--events OUT.csv] [--board DIR] [--no-site] [--verbose]\n"
    "                            [--dump DIR] [--oracle SIGMA_D_PX[,SIGMA_UV_PX]]\n"
    "       headcount replay DIR --bench [--config FILE] [--set key=value ...]\n"
    "\n"
    "Runs the whole pipeline (background, shadow, subtraction stereo, labeling, EKF tracking,\n"
    "counting) on a replay directory (docs/replay-format.md), frame by frame as fast as possible.\n"
    "Configuration: --board's board.conf (default board/host-sim, skipped when absent), then\n"
    "DIR/site.conf (count lines and zones; --no-site skips it), then --config, then each --set.\n"
    "Camera geometry always comes from DIR/calib.ini.\n"
    "\n"
    "  --tracks OUT.csv  reported tracks per frame: frame,id,x_mm,y_mm,z_mm,u,v,d (d in px); confirmed\n"
    "                    and measured within the last vision.track.report_misses frames\n"
    "  --counts OUT.json {\"frames\":N,\"lines\":[{\"name\",\"in\",\"out\"}],\"zones\":[{\"name\",\"occupancy_max\"}]}\n"
    "  --events OUT.csv  crossings: frame,id,line,direction (the format of truth/events.csv)\n"
    "                    Counts and events are what the appliance publishes by the last frame: a\n"
    "                    crossing made in the last ~2 s while the person was hidden may still be pending\n"
    "  --settle          count those too, as if their tracks were lost for good (as headcount eval does)\n"
    "  --verbose         one line per frame on stderr: foreground, regions, candidates, tracks\n"
    "  --oracle SIGMA_D_PX[,SIGMA_UV_PX]\n"
    "                    the tracker and counter alone, on the truth people as candidates (see\n"
    "                    headcount eval --help; needs DIR/truth)\n"
    "  --dump DIR        write DIR/disparity/NNNNNN.pgm (16-bit, disparity x 16) for every frame and\n"
    "                    DIR/background_disparity.pgm (the learned background's, last matched)\n"
    "  --bench           load every frame into memory first, run the pipeline with no I/O and print\n"
    "                    per-stage times; the last line is ms_per_frame=<mean over frames after the\n"
    "                    background has learned>. Frames are played again until 200 are timed.\n"
    "\n"
    "Exit status: 0 done, 1 on a read/config error, 2 on a usage error.\n";

namespace {

int run_bench(const ReplayOptions& o) {
  Config cfg;
  hal::CameraInfo info;
  fw::PipelineConfig pcfg;
  std::string err;
  if (!make_replay_config(o, cfg, info, pcfg, err)) {
    std::fprintf(stderr, "headcount replay: %s\n", err.c_str());
    return 1;
  }
  drivers::LinuxClock clock;
  drivers::ReplayCamera cam(o.dir, false, false, hal::PixelFormat::rgb8, clock);
  if (cam.open() != hal::Status::ok) {
    std::fprintf(stderr, "headcount replay: cannot open %s: %s\n", o.dir.c_str(), cam.last_error().c_str());
    return 1;
  }
  const std::uint32_t stride = info.width * 3u, bytes = stride * info.height;
  std::vector<std::vector<std::uint8_t>> lefts, rights;
  for (;;) {
    std::vector<std::uint8_t> l(bytes), r(bytes);
    hal::StereoFrame f;
    f.left = {l.data(), bytes, info.width, info.height, stride, hal::PixelFormat::rgb8};
    f.right = {r.data(), bytes, info.width, info.height, stride, hal::PixelFormat::rgb8};
    const hal::Status s = cam.grab(f, 1000);
    if (s == hal::Status::end_of_stream) break;
    if (s != hal::Status::ok) {
      std::fprintf(stderr, "headcount replay: %s\n", cam.last_error().c_str());
      return 1;
    }
    lefts.push_back(std::move(l));
    rights.push_back(std::move(r));
  }
  if (lefts.empty()) {
    std::fprintf(stderr, "headcount replay: %s has no frames\n", o.dir.c_str());
    return 1;
  }
  auto pipe = std::make_unique<fw::Pipeline>();
  if (pipe->init(pcfg) != fw::PipelineStatus::ok) {
    std::fprintf(stderr, "headcount replay: the pipeline rejected the configuration\n");
    return 1;
  }
  auto out = std::make_unique<fw::PipelineOutput>();
  std::uint64_t sum[6] = {}, total_us = 0, fg_px = 0;
  long timed = 0, learning = 0;
  for (int pass = 0; pass < 50 && timed < 200; ++pass) {
    for (std::size_t i = 0; i < lefts.size(); ++i) {
      fw::FrameIn in;
      in.left = {lefts[i].data(), info.width, info.height, static_cast<int>(stride), 3};
      in.right = {rights[i].data(), info.width, info.height, static_cast<int>(stride), 3};
      const std::uint64_t t0 = drivers::monotonic_now_us();
      pipe->step(in, *out, drivers::monotonic_now_us);
      const std::uint64_t t1 = drivers::monotonic_now_us();
      if (out->background_learning) {
        ++learning;
        continue;
      }
      const fw::StageTimes& t = out->times;
      sum[0] += t.background_us;
      sum[1] += t.shadow_us;
      sum[2] += t.stereo_us;
      sum[3] += t.label_us;
      sum[4] += t.track_us;
      sum[5] += t.count_us;
      total_us += t1 - t0;
      fg_px += out->foreground_px;
      ++timed;
    }
  }
  if (timed == 0) {
    std::fprintf(stderr, "headcount replay: the background never finished learning (%ld frames)\n", learning);
    return 1;
  }
  const double n = static_cast<double>(timed);
  static const char* kNames[] = {"background", "shadow", "stereo", "label", "track", "count"};
  std::printf("frames=%zu timed=%ld learning=%ld size=%dx%d max_disparity=%d\n", lefts.size(), timed, learning,
              info.width, info.height, pcfg.max_disparity);
  std::printf("foreground_pct=%.2f\n", 100.0 * static_cast<double>(fg_px) / n / (info.width * info.height));
  for (int k = 0; k < 6; ++k) std::printf("stage_%s_ms=%.4f\n", kNames[k], static_cast<double>(sum[k]) / n / 1000.0);
  std::printf("ms_per_frame=%.4f\n", static_cast<double>(total_us) / n / 1000.0);
  return 0;
}

void json_string(std::FILE* f, const char* s) {
  std::fputc('"', f);
  for (; *s; ++s) {
    if (*s == '"' || *s == '\\') std::fputc('\\', f);
    std::fputc(*s, f);
  }
  std::fputc('"', f);
}

}  // namespace

int cmd_replay(int argc, char** argv) {
  Args args(argc, argv, 1,
            {{"--config", true, false}, {"--set", true, true}, {"--tracks", true, false}, {"--counts", true, false},
             {"--events", true, false}, {"--settle", false, false}, {"--bench", false, false}, {"--board", true, false},
             {"--no-site", false, false}, {"--verbose", false, false}, {"--dump", true, false},
             {"--oracle", true, false}});
  if (args.help()) {
    std::fputs(kReplayHelp, stdout);
    return 0;
  }
  if (!args.ok()) return usage_error("replay", args.error());
  if (args.positional().size() != 1) return usage_error("replay", "exactly one replay directory DIR is required");
  ReplayOptions o;
  o.dir = args.positional()[0];
  o.board_dir = args.get("--board", o.board_dir);
  o.config_file = args.get("--config");
  o.sets = args.all("--set");
  o.use_site = !args.has("--no-site");
  if (args.has("--bench")) return run_bench(o);
  if (args.has("--oracle")) {
    OracleParams op;
    if (!parse_oracle_arg(args.get("--oracle"), op))
      return usage_error("replay", "--oracle takes SIGMA_D_PX[,SIGMA_UV_PX], each a number >= 0");
    std::string e;
    if (!use_oracle_candidates(o, op, e)) {
      std::fprintf(stderr, "headcount replay: %s\n", e.c_str());
      return 1;
    }
  }
  if (!args.has("--tracks") && !args.has("--counts") && !args.has("--events"))
    return usage_error("replay", "nothing to write: give --tracks, --counts, --events, or --bench");

  std::FILE* tracks = nullptr;
  std::FILE* events = nullptr;
  if (args.has("--tracks") && !(tracks = std::fopen(args.get("--tracks").c_str(), "w"))) {
    std::fprintf(stderr, "headcount replay: cannot write %s\n", args.get("--tracks").c_str());
    return 1;
  }
  if (args.has("--events") && !(events = std::fopen(args.get("--events").c_str(), "w"))) {
    std::fprintf(stderr, "headcount replay: cannot write %s\n", args.get("--events").c_str());
    if (tracks) std::fclose(tracks);
    return 1;
  }
  if (tracks) std::fputs("frame,id,x_mm,y_mm,z_mm,u,v,d\n", tracks);
  if (events) std::fputs("frame,id,line,direction\n", events);
  std::uint32_t in_count[hc::cap::kMaxLines] = {}, out_count[hc::cap::kMaxLines] = {};
  int occ_max[hc::cap::kMaxZones] = {};
  fw::PipelineConfig pcfg;
  std::string err;
  const bool verbose = args.has("--verbose");
  const std::string dump = args.get("--dump");
  if (std::string e; !dump.empty() && !drivers::make_directories(dump + "/disparity", e)) {
    std::fprintf(stderr, "headcount replay: %s\n", e.c_str());
    return 1;
  }
  std::uint32_t last_frame = 0;
  const bool settle = args.has("--settle");
  const auto add_events = [&](std::uint32_t frame, const fw::PipelineOutput& out, const fw::Pipeline& pipe) {
    for (int i = 0; i < out.n_events; ++i) {
      const fw::CrossingEvent& e = out.events[i];
      (e.direction == fw::Direction::in ? in_count : out_count)[e.line] += 1;
      if (events)
        std::fprintf(events, "%u,%u,%s,%s\n", frame, e.track_id, pipe.config().lines[e.line].name,
                     e.direction == fw::Direction::in ? "in" : "out");
    }
  };
  const long frames = run_replay(
      o,
      [&](std::uint32_t frame, const fw::PipelineOutput& out, const fw::Pipeline& pipe) {
        last_frame = frame;
        if (!dump.empty()) {
          char name[32];
          std::snprintf(name, sizeof name, "/disparity/%06u.pgm", frame);
          std::string e;
          const fw::ImageView<const std::uint16_t> d = pipe.disparity_q4(), b = pipe.background_disparity_q4();
          bool ok = drivers::write_pgm16(dump + name, d.width, d.height, d.data, d.stride, e);
          if (ok && b.valid()) ok = drivers::write_pgm16(dump + "/background_disparity.pgm", b.width, b.height, b.data, b.stride, e);
          if (!ok) {
            std::fprintf(stderr, "headcount replay: %s\n", e.c_str());
            return false;
          }
        }
        if (verbose) {
          const fw::PipelineDiagnostics d = pipe.diagnostics();
          std::fprintf(stderr,
                       "frame %u: fg %u px, regions %d, person-sized %d, tracks %d (confirmed %d), on background %u px, ghosts %u (vacated places %u), bad covariance %u, guided cuts %u\n",
                       frame, out.foreground_px, d.regions, d.measurements, out.n_tracks, out.people_tracked,
                       d.bg_depth_dropped_px, d.ghost_regions, d.vacated_places, d.bad_covariance, d.guided_cuts);
          const fw::Region* rg = nullptr;
          const int nr = pipe.regions(&rg);
          for (int i = 0; i < nr; ++i)
            std::fprintf(stderr, "  region %d px  box u %d..%d v %d..%d = %d x %d mm  d %.2f\n", rg[i].n_px, rg[i].min_u,
                         rg[i].max_u, rg[i].min_v, rg[i].max_v,
                         fw::pixels_to_mm_q8(pipe.geometry(), rg[i].max_u - rg[i].min_u + 1, rg[i].disparity_q8),
                         fw::pixels_to_mm_q8(pipe.geometry(), rg[i].max_v - rg[i].min_v + 1, rg[i].disparity_q8),
                         rg[i].disparity_q8 / 256.0);
          const fw::Measurement* m = nullptr;
          const int nm = pipe.measurements(&m);
          for (int i = 0; i < nm; ++i)
            std::fprintf(stderr, "  candidate x,y,z %d,%d,%d mm  w x h %d x %d mm  %d px  u,v,d %.1f,%.1f,%.3f  box u %d..%d v %d..%d\n",
                         m[i].x_mm, m[i].y_mm, m[i].z_mm, m[i].width_mm, m[i].height_mm, m[i].n_px, m[i].u_q4 / 16.0,
                         m[i].v_q4 / 16.0, m[i].d_q8 / 256.0, m[i].min_u, m[i].max_u, m[i].min_v, m[i].max_v);
          for (int i = 0; i < out.n_tracks; ++i)
            std::fprintf(stderr, "  track %u%s x,y,z %d,%d,%d%s\n", out.tracks[i].id, out.tracks[i].confirmed ? "" : "?",
                         out.tracks[i].pos.x_mm, out.tracks[i].pos.y_mm, out.tracks[i].pos.z_mm,
                         out.tracks[i].confirmed && !out.tracks[i].reported ? " (coasting, not reported)" : "");
        }
        for (int i = 0; tracks && i < out.n_tracks; ++i) {
          const fw::TrackReport& t = out.tracks[i];
          if (!t.reported) continue;
          std::fprintf(tracks, "%u,%u,%d,%d,%d,%d,%d,%.4f\n", frame, t.id, t.pos.x_mm, t.pos.y_mm, t.pos.z_mm, t.u_px,
                       t.v_px, t.disparity_q4 / 16.0);
        }
        add_events(frame, out, pipe);
        for (int z = 0; z < out.n_zones; ++z) occ_max[z] = std::max<int>(occ_max[z], out.zone_occupancy[z]);
        return true;
      },
      pcfg, err,
      [&](const fw::PipelineOutput& out, const fw::Pipeline& pipe) {  // crossings still pending at the end
        if (settle) add_events(last_frame, out, pipe);
      });
  if (tracks) std::fclose(tracks);
  if (events) std::fclose(events);
  if (frames < 0) {
    std::fprintf(stderr, "headcount replay: %s\n", err.c_str());
    return 1;
  }
  if (args.has("--counts")) {
    std::FILE* f = std::fopen(args.get("--counts").c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "headcount replay: cannot write %s\n", args.get("--counts").c_str());
      return 1;
    }
    std::fprintf(f, "{\"frames\":%ld,\"lines\":[", frames);
    for (int i = 0; i < pcfg.n_lines; ++i) {
      std::fputs(i ? ",{\"name\":" : "{\"name\":", f);
      json_string(f, pcfg.lines[i].name);
      std::fprintf(f, ",\"in\":%u,\"out\":%u}", in_count[i], out_count[i]);
    }
    std::fputs("],\"zones\":[", f);
    for (int i = 0; i < pcfg.n_zones; ++i) {
      std::fputs(i ? ",{\"name\":" : "{\"name\":", f);
      json_string(f, pcfg.zones[i].name);
      std::fprintf(f, ",\"occupancy_max\":%d}", occ_max[i]);
    }
    std::fputs("]}\n", f);
    std::fclose(f);
  }
  std::fprintf(stderr, "headcount replay: %ld frames\n", frames);
  return 0;
}

}  // namespace hc::app
