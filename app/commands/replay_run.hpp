// app/commands/replay_run.hpp — shared by `headcount replay` and `headcount eval`: config for a replay directory, and the frame loop.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "firmware/pipeline.hpp"
#include "hal/camera.hpp"

namespace hc::app {

struct ReplayOptions {
  std::string dir;                           // replay directory (docs/replay-format.md)
  std::string board_dir = "board/host-sim";  // defaults: its board.conf (skipped when absent)
  std::string config_file;                   // laid over DIR/site.conf
  std::vector<std::string> sets;             // key=value, last
  bool use_site = true;                      // DIR/site.conf for lines and zones
  // Optional (eval --oracle): per frame, before the pipeline steps, writes up to `capacity` person
  // candidates for it and returns how many; they replace the vision front end's
  // (Pipeline::override_measurements).
  std::function<int(std::uint32_t frame, const fw::Pipeline& pipe, fw::Measurement* out, int capacity)> candidates;
};

// board.conf (if found) + DIR/site.conf (if present and use_site) + --config + --set; camera
// geometry from DIR/calib.ini. false with err on any failure.
bool make_replay_config(const ReplayOptions& o, Config& cfg, hal::CameraInfo& info, fw::PipelineConfig& pcfg,
                        std::string& err);

// Per frame of the replay: its file number, the pipeline's output and the pipeline (for its
// intermediate images). Return false to stop early.
using ReplayFrameFn = std::function<bool(std::uint32_t frame, const fw::PipelineOutput& out, const fw::Pipeline& pipe)>;

// Plays the whole directory through a fresh pipeline. Returns the number of frames processed,
// or -1 with err set.
// at_end (optional) gets, after the last frame, the crossings still pending then (Pipeline::finish):
// out holds only events.
using ReplayEndFn = std::function<void(const fw::PipelineOutput& out, const fw::Pipeline& pipe)>;
long run_replay(const ReplayOptions& o, const ReplayFrameFn& fn, fw::PipelineConfig& pcfg_out, std::string& err,
                const ReplayEndFn& at_end = {});

}  // namespace hc::app
