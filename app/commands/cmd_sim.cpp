// app/commands/cmd_sim.cpp — `headcount sim --scenario S.ini --out DIR [--frames N] [--set K=V]`: render a scenario to a replay directory.
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "imageio/image_io.hpp"
#include "linux/linux_clock.hpp"
#include "replay/replay_truth.hpp"
#include "replay/replay_writer.hpp"
#include "sim/sim_camera.hpp"

namespace hc::app {

static const char kSimHelp[] =
    "usage: headcount sim --scenario S.ini --out DIR [--frames N] [--seed N] [--set KEY=VALUE ...] [--no-truth]\n"
    "\n"
    "Renders a simulator scenario (docs/sim.md) into a replay directory (docs/replay-format.md):\n"
    "calib.ini, site.conf, left/ and right/ PNG frames and, unless --no-truth, truth/ with\n"
    "tracks.csv, events.csv, zones.csv, disparity/, shadow/ and ids/ per frame.\n"
    "\n"
    "  --scenario FILE  scenario INI (e.g. board/host-sim/scenarios/sparse.ini)\n"
    "  --out DIR        output directory (created; existing frames are overwritten)\n"
    "  --frames N       render N frames instead of the scenario's `frames` (needed when it is 0)\n"
    "  --seed N         override the scenario's seed\n"
    "  --set KEY=VALUE  override a scenario key after the file (docs/sim.md), e.g.\n"
    "                   --set personal_space_mm=300; repeatable, applied in order\n"
    "  --no-truth       write only calib.ini, site.conf and the frames\n"
    "\n"
    "The image geometry (width, height, focal_px, cx, cy, baseline_mm, fps) is the scenario's.\n"
    "Exit status: 0 done, 1 on a scenario or write error, 2 on a usage error.\n";

namespace {

// Writes one Bayer mosaic of an RGB8 image: each site keeps the pattern's colour sample.
void mosaic(const hal::ImageBuffer& rgb, const char* pattern, std::vector<std::uint8_t>& out) {
  out.resize(static_cast<std::size_t>(rgb.width) * rgb.height);
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x) {
      const char c = pattern[(y & 1) * 2 + (x & 1)];
      const int ch = c == 'R' ? 0 : (c == 'G' ? 1 : 2);
      out[static_cast<std::size_t>(y) * rgb.width + static_cast<std::size_t>(x)] =
          rgb.data[static_cast<std::size_t>(y) * rgb.stride_bytes + static_cast<std::size_t>(x) * 3 + static_cast<std::size_t>(ch)];
    }
}

}  // namespace

int cmd_sim(int argc, char** argv) {
  Args args(argc, argv, 1,
            {{"--scenario", true, false}, {"--out", true, false}, {"--frames", true, false}, {"--seed", true, false},
             {"--set", true, true}, {"--no-truth", false, false}});
  if (args.help()) {
    std::fputs(kSimHelp, stdout);
    return 0;
  }
  if (!args.ok()) return usage_error("sim", args.error());
  if (!args.positional().empty()) return usage_error("sim", "unexpected argument '" + args.positional()[0] + "'");
  if (!args.has("--scenario") || !args.has("--out")) return usage_error("sim", "--scenario FILE and --out DIR are required");
  drivers::sim::Scenario sc;
  std::string err;
  if (!drivers::sim::load_scenario(args.get("--scenario"), sc, err)) {
    std::fprintf(stderr, "headcount sim: %s\n", err.c_str());
    return 1;
  }
  for (const std::string& kv : args.all("--set")) {
    if (kv.find('=') == std::string::npos) return usage_error("sim", "--set needs KEY=VALUE, got '" + kv + "'");
    if (!drivers::sim::override_scenario(kv, "--set", sc, err)) {
      std::fprintf(stderr, "headcount sim: %s\n", err.c_str());
      return 1;
    }
  }
  std::uint32_t frames = sc.frames;
  if (args.has("--frames")) {
    const std::string text = args.get("--frames");  // get() returns a copy: keep it alive for `end`
    char* end = nullptr;
    const unsigned long v = std::strtoul(text.c_str(), &end, 10);
    if (end == nullptr || *end != '\0' || v == 0 || v > 999999) return usage_error("sim", "--frames must be 1..999999");
    frames = static_cast<std::uint32_t>(v);
  }
  if (frames == 0) return usage_error("sim", "the scenario is endless (frames = 0): give --frames N");
  std::uint64_t seed = 0;
  if (args.has("--seed")) {
    const std::string text = args.get("--seed");
    char* end = nullptr;
    seed = std::strtoull(text.c_str(), &end, 10);
    if (end == nullptr || *end != '\0' || text.empty()) return usage_error("sim", "--seed must be a whole number");
  }
  const bool truth = !args.has("--no-truth");

  hal::CameraInfo info;
  info.width = static_cast<std::uint16_t>(sc.width);
  info.height = static_cast<std::uint16_t>(sc.height);
  info.format = hal::PixelFormat::rgb8;
  info.focal_px = sc.focal_px > 0 ? sc.focal_px : 513.5 * sc.width / 640.0;
  info.cx_px = sc.cx >= 0 ? sc.cx : (sc.width - 1) / 2.0;
  info.cy_px = sc.cy >= 0 ? sc.cy : (sc.height - 1) / 2.0;
  info.baseline_mm = sc.baseline_mm;
  info.fps = sc.fps;
  const std::string bayer = sc.bayer;
  drivers::LinuxClock clock;
  drivers::sim::Scenario endless = sc;
  endless.frames = 0;  // this command decides the count (--frames may exceed the scenario's)
  drivers::sim::SimCamera cam(endless, info, seed, false, clock);
  cam.set_paced(false);  // render as fast as possible; the scene still steps 1/fps per frame
  if (cam.open() != hal::Status::ok) {
    std::fprintf(stderr, "headcount sim: %s\n", cam.last_error().c_str());
    return 1;
  }
  drivers::sim::Scene& scene = *cam.scene();
  scene.set_truth(truth);
  const std::string out = args.get("--out");
  drivers::ReplayWriter writer;
  if (!writer.open(out, info, err, bayer) || !writer.write_site_conf(scene.site_conf_text(), err)) {
    std::fprintf(stderr, "headcount sim: %s\n", err.c_str());
    return 1;
  }
  std::FILE* tracks = nullptr;
  std::FILE* events = nullptr;
  std::FILE* zones = nullptr;
  if (truth) {
    if (!drivers::make_directories(out + "/truth/disparity", err) || !drivers::make_directories(out + "/truth/shadow", err) ||
        !drivers::make_directories(out + "/truth/ids", err)) {
      std::fprintf(stderr, "headcount sim: %s\n", err.c_str());
      return 1;
    }
    tracks = std::fopen((out + "/truth/tracks.csv").c_str(), "wb");
    events = std::fopen((out + "/truth/events.csv").c_str(), "wb");
    zones = std::fopen((out + "/truth/zones.csv").c_str(), "wb");
    if (tracks == nullptr || events == nullptr || zones == nullptr) {
      std::fprintf(stderr, "headcount sim: %s/truth: cannot create the CSV files\n", out.c_str());
      return 1;
    }
    std::fprintf(tracks, "%s\n", drivers::kTracksHeader);
    std::fprintf(events, "%s\n", drivers::kEventsHeader);
    std::fprintf(zones, "%s\n", drivers::kZonesHeader);
  }
  const std::size_t stride = static_cast<std::size_t>(info.width) * 3;
  std::vector<std::uint8_t> lbuf(stride * info.height), rbuf(stride * info.height), mos;
  hal::StereoFrame frame;
  frame.left = hal::ImageBuffer{lbuf.data(), static_cast<std::uint32_t>(lbuf.size()), info.width, info.height,
                                static_cast<std::uint32_t>(stride), hal::PixelFormat::rgb8};
  frame.right = frame.left;
  frame.right.data = rbuf.data();
  int rc = 0;
  std::uint32_t n_events = 0;
  for (std::uint32_t i = 0; i < frames && rc == 0; ++i) {
    const hal::Status s = cam.grab(frame, 1000);
    if (s != hal::Status::ok) {
      std::fprintf(stderr, "headcount sim: frame %u: %s\n", i, hal::to_string(s));
      rc = 1;
      break;
    }
    bool ok;
    if (bayer.empty()) {
      ok = writer.write_frame(frame, err);
    } else {
      std::vector<std::uint8_t> lm, rm;
      mosaic(frame.left, bayer.c_str(), lm);
      mosaic(frame.right, bayer.c_str(), rm);
      hal::StereoFrame raw = frame;
      raw.left = hal::ImageBuffer{lm.data(), static_cast<std::uint32_t>(lm.size()), info.width, info.height,
                                  info.width, hal::PixelFormat::gray8};
      raw.right = raw.left;
      raw.right.data = rm.data();
      ok = writer.write_frame(raw, err);
    }
    if (!ok) {
      std::fprintf(stderr, "headcount sim: %s\n", err.c_str());
      rc = 1;
      break;
    }
    if (!truth) continue;
    const std::string stem = drivers::replay_frame_name(i);
    if (!drivers::write_pgm16(out + "/truth/disparity/" + stem + ".pgm", info.width, info.height, scene.disparity_q4(),
                              info.width, err) ||
        !drivers::write_image8(out + "/truth/shadow/" + stem + ".pgm", info.width, info.height, 1, scene.labels(),
                               info.width, err) ||
        !drivers::write_pgm16(out + "/truth/ids/" + stem + ".pgm", info.width, info.height, scene.person_ids(),
                              info.width, err)) {
      std::fprintf(stderr, "headcount sim: %s\n", err.c_str());
      rc = 1;
      break;
    }
    for (int k = 0; k < scene.truth_count(); ++k) {
      const auto& t = scene.truth(k);
      if (t.visible_px == 0) continue;  // in the scene but not in the left image
      std::fprintf(tracks, "%u,%d,%.1f,%.1f,%.1f,%.2f,%.2f,%d,%d,%d,%d\n", i, t.id, t.cog_mm[0], t.cog_mm[1], t.cog_mm[2],
                   t.u, t.v, t.bbox_x, t.bbox_y, t.bbox_w, t.bbox_h);
    }
    for (int k = 0; k < scene.event_count(); ++k) {
      const auto& e = scene.event(k);
      std::fprintf(events, "%u,%d,%s,%s\n", i, e.id, scene.line_name(e.line), e.in ? "in" : "out");
      ++n_events;
    }
    for (int z = 0; z < scene.zone_count(); ++z)
      std::fprintf(zones, "%u,%s,%d\n", i, scene.zone_name(z), scene.zone_occupancy(z));
  }
  for (std::FILE* f : {tracks, events, zones})
    if (f != nullptr && std::fclose(f) != 0) rc = 1;
  if (rc == 0)
    std::fprintf(stderr, "headcount sim: wrote %u frames of '%s' (%dx%d) to %s; %u crossing events%s\n",
                 writer.frames_written(), sc.name.c_str(), sc.width, sc.height, out.c_str(), n_events,
                 scene.dropped_arrivals() > 0 ? " (some arrivals dropped: scene full)" : "");
  return rc;
}

}  // namespace hc::app
