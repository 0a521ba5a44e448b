// app/commands/cmd_record.cpp — `headcount record`: frames from the board's camera -> a replay directory (audit clip).
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "drivers_factory.hpp"
#include "linux/linux_clock.hpp"
#include "replay/replay_writer.hpp"
#include "signals.hpp"

namespace hc::app {

static const char kRecordHelp[] =
    "usage: headcount record --board DIR --out DIR --frames N [--config FILE] [--set key=value ...]\n"
    "\n"
    "Records N frames from the board's camera (any camera.driver) into the replay format, as the\n"
    "appliance sees them: rectified when camera.calibration is set. DIR/calib.ini carries the\n"
    "geometry, DIR/site.conf the count lines and zones of the configuration, so that\n"
    "`headcount replay` on a laptop counts the clip like the appliance did. Stop early with Ctrl-C.\n"
    "\n"
    "  --board DIR      board folder holding board.conf (e.g. board/rpi4-bb2)\n"
    "  --out DIR        replay directory to create\n"
    "  --frames N       how many frames to record (1..1000000)\n"
    "  --config FILE    site configuration laid over board.conf\n"
    "  --set key=value  override one key (repeatable)\n"
    "\n"
    "Exit status: 0 when N frames (or all a finite source had) were written, 1 on a camera or\n"
    "write error (no frame for camera.timeout_ms, unplugged, disk full), 2 on a usage error.\n";

int cmd_record(int argc, char** argv) {
  Args args(argc, argv, 1,
            {{"--board", true, false}, {"--out", true, false}, {"--frames", true, false}, {"--config", true, false},
             {"--set", true, true}});
  if (args.help()) {
    std::fputs(kRecordHelp, stdout);
    return 0;
  }
  if (!args.ok()) return usage_error("record", args.error());
  if (!args.positional().empty()) return usage_error("record", "unexpected argument '" + args.positional()[0] + "'");
  if (!args.has("--board")) return usage_error("record", "--board DIR is required");
  if (!args.has("--out")) return usage_error("record", "--out DIR is required");
  if (!args.has("--frames")) return usage_error("record", "--frames N is required");
  char* end = nullptr;
  const std::string frames_text = args.get("--frames");
  const long n_frames = std::strtol(frames_text.c_str(), &end, 10);
  if (*end || n_frames < 1 || n_frames > 1000000) return usage_error("record", "--frames must be 1..1000000");

  Config cfg;
  std::string err;
  if (!load_layered_config(args.get("--board"), args.get("--config"), args.all("--set"), cfg, err)) {
    std::fprintf(stderr, "headcount record: configuration error: %s\n", err.c_str());
    return 1;
  }
  drivers::LinuxClock clock;
  std::unique_ptr<hal::StereoCamera> cam = make_camera(cfg, clock, err);
  if (!cam) {
    std::fprintf(stderr, "headcount record: %s\n", err.c_str());
    return 1;
  }
  hal::Status s = cam->open();
  if (s != hal::Status::ok) {
    std::fprintf(stderr, "headcount record: camera '%s': open failed: %s\n", cam->name(), hal::to_string(s));
    return 1;
  }
  hal::CameraInfo info;
  s = cam->info(info);
  if (s != hal::Status::ok) {
    std::fprintf(stderr, "headcount record: camera '%s': no geometry: %s\n", cam->name(), hal::to_string(s));
    cam->close();
    return 1;
  }
  drivers::ReplayWriter writer;
  if (!writer.open(args.get("--out"), info, err)) {
    std::fprintf(stderr, "headcount record: %s\n", err.c_str());
    cam->close();
    return 1;
  }
  // site.conf: the count lines and zones in force, so the clip replays with the same geometry.
  std::istringstream all(cfg.to_file_text());
  std::string line, site = "# site.conf — count lines and zones in force when this clip was recorded\n";
  while (std::getline(all, line))
    if (line.rfind("line.", 0) == 0 || line.rfind("zone.", 0) == 0) site += line + "\n";
  if (!writer.write_site_conf(site, err)) {
    std::fprintf(stderr, "headcount record: %s\n", err.c_str());
    cam->close();
    return 1;
  }

  const std::size_t bpp = hal::bytes_per_pixel(info.format);
  std::vector<std::uint8_t> left(static_cast<std::size_t>(info.width) * info.height * bpp), right(left.size());
  hal::StereoFrame f;
  f.left = {left.data(), static_cast<std::uint32_t>(left.size()), info.width, info.height,
            static_cast<std::uint32_t>(info.width * bpp), info.format};
  f.right = {right.data(), static_cast<std::uint32_t>(right.size()), info.width, info.height,
             static_cast<std::uint32_t>(info.width * bpp), info.format};
  const std::uint64_t timeout_us = static_cast<std::uint64_t>(cfg.get_int("camera.timeout_ms")) * 1000u;
  install_stop_signals();
  std::uint64_t last_us = clock.now_us();
  std::uint32_t dropped = 0;
  int rc = 0;
  while (writer.frames_written() < static_cast<std::uint32_t>(n_frames) && !stop_requested().load()) {
    s = cam->grab(f, 100);
    if (s == hal::Status::end_of_stream) {
      std::fprintf(stderr, "headcount record: the source ended after %u frames\n", writer.frames_written());
      break;
    }
    if (s == hal::Status::timeout && clock.now_us() - last_us <= timeout_us) continue;
    if (s != hal::Status::ok) {
      std::fprintf(stderr, "headcount record: camera '%s': %s after %u frames\n", cam->name(),
                   s == hal::Status::timeout ? "no frame for camera.timeout_ms" : hal::to_string(s),
                   writer.frames_written());
      rc = 1;
      break;
    }
    last_us = clock.now_us();
    dropped += f.dropped;
    if (!writer.write_frame(f, err)) {
      std::fprintf(stderr, "headcount record: %s\n", err.c_str());
      rc = 1;
      break;
    }
  }
  cam->close();
  std::fprintf(stderr, "headcount record: %u frames (%ux%u %s) written to %s; %u dropped by the camera\n",
               writer.frames_written(), info.width, info.height, info.format == hal::PixelFormat::rgb8 ? "rgb8" : "gray8",
               args.get("--out").c_str(), dropped);
  return rc;
}

}  // namespace hc::app
