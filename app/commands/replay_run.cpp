// app/commands/replay_run.cpp — config for a replay directory and the frame loop shared by replay and eval.
#include "commands/replay_run.hpp"

#include <sys/stat.h>

#include <memory>

#include "cli.hpp"
#include "linux/linux_clock.hpp"
#include "pipeline_config.hpp"
#include "replay/replay_camera.hpp"
#include "replay/replay_truth.hpp"

namespace hc::app {

namespace {
bool file_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
}  // namespace

bool make_replay_config(const ReplayOptions& o, Config& cfg, hal::CameraInfo& info, fw::PipelineConfig& pcfg,
                        std::string& err) {
  drivers::ReplayCalib calib;
  if (!drivers::read_calib(o.dir, calib, err)) return false;
  info = calib.info;
  if (!o.board_dir.empty() && file_exists(o.board_dir + "/board.conf") && !cfg.load_file(o.board_dir + "/board.conf", err))
    return false;
  const std::string site = o.dir + "/site.conf";
  if (o.use_site && file_exists(site) && !cfg.load_file(site, err)) return false;
  if (!o.config_file.empty() && !cfg.load_file(o.config_file, err)) return false;
  for (const auto& s : o.sets)
    if (!cfg.set_assignment(s, "--set", err)) return false;
  if (!cfg.validate(err)) return false;
  // The replay's own geometry wins over the board's camera keys.
  info.format = hal::PixelFormat::rgb8;
  if (info.fps <= 0) info.fps = cfg.get_real("camera.fps") > 0 ? cfg.get_real("camera.fps") : 30.0;
  return make_pipeline_config(cfg, info, pcfg, err);
}

long run_replay(const ReplayOptions& o, const ReplayFrameFn& fn, fw::PipelineConfig& pcfg, std::string& err,
                const ReplayEndFn& at_end) {
  Config cfg;
  hal::CameraInfo info;
  if (!make_replay_config(o, cfg, info, pcfg, err)) return -1;
  drivers::LinuxClock clock;
  drivers::ReplayCamera cam(o.dir, false, false, hal::PixelFormat::rgb8, clock);
  if (cam.open() != hal::Status::ok) {
    err = "cannot open replay " + o.dir + ": " + cam.last_error();
    return -1;
  }
  auto pipe = std::make_unique<fw::Pipeline>();
  if (pipe->init(pcfg) != fw::PipelineStatus::ok) {
    err = "the pipeline rejected the configuration (geometry, sizes or stage parameters)";
    return -1;
  }
  const std::uint32_t stride = info.width * 3u, bytes = stride * info.height;
  std::vector<std::uint8_t> left(bytes), right(bytes);
  hal::StereoFrame f;
  f.left = {left.data(), bytes, info.width, info.height, stride, hal::PixelFormat::rgb8};
  f.right = {right.data(), bytes, info.width, info.height, stride, hal::PixelFormat::rgb8};
  auto out = std::make_unique<fw::PipelineOutput>();
  std::vector<fw::Measurement> given(o.candidates ? 4 * hc::cap::kMaxMeasurements : 0);
  long n = 0;
  for (;;) {
    const hal::Status s = cam.grab(f, 1000);
    if (s == hal::Status::end_of_stream) break;
    if (s != hal::Status::ok) {
      err = "replay frame " + std::to_string(cam.next_frame()) + ": " + cam.last_error();
      return -1;
    }
    fw::FrameIn in;
    in.left = {left.data(), info.width, info.height, static_cast<int>(stride), 3};
    in.right = {right.data(), info.width, info.height, static_cast<int>(stride), 3};
    in.timestamp_us = f.timestamp_us;
    if (o.candidates)
      pipe->override_measurements(given.data(), o.candidates(f.sequence, *pipe, given.data(), static_cast<int>(given.size())));
    pipe->step(in, *out, nullptr);
    ++n;
    if (!fn(f.sequence, *out, *pipe)) return n;
  }
  if (at_end) {
    pipe->finish(*out);
    at_end(*out, *pipe);
  }
  return n;
}

}  // namespace hc::app
