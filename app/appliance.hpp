// app/appliance.hpp — the appliance: camera -> pipeline -> totals -> building interfaces, one frame per step().
#pragma once
#include <atomic>
#include <memory>
#include <string>

#include "config/config.hpp"
#include "counters.hpp"
#include "event_log.hpp"
#include "firmware/image.hpp"
#include "firmware/pipeline.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/watchdog.hpp"
#include "io/building_io.hpp"
#include "seqlock.hpp"
#include "state.hpp"

namespace hc::app {

enum class StepResult : std::uint8_t { frame, no_frame, end_of_stream };

// Thread safety: init/step/run/shutdown on one thread (the vision thread); the request_*()
// calls and snapshot() may come from any thread (console, Modbus).
class Appliance {
 public:
  Appliance();
  ~Appliance();

  // May allocate. camera/clock overrides are for tests (nullptr = from the configuration).
  [[nodiscard]] bool init(const Config& cfg, std::string& err, std::unique_ptr<hal::StereoCamera> camera = nullptr,
                          hal::Clock* clock = nullptr);
  // Grab, process and publish one frame. Never allocates once init() has returned.
  StepResult step();
  // Steps until `stop` is set, run.frames is reached or the stream ends. Prints the status line.
  int run(const std::atomic<bool>& stop);
  void shutdown();

  void request_relearn() { relearn_requested_.store(true); }
  void request_restart() { restart_requested_.store(true); }
  bool restart_requested() const { return restart_requested_.load(); }
  Snapshot snapshot() const;  // a copy of the last published state
  const Config& config() const { return *cfg_; }
  EventLog& log() { return log_; }
  CountTotals& totals() { return totals_; }
  hal::Clock& clock() { return *clock_; }
  const fw::PipelineOutput& last_output() const { return out_; }
  const fw::PipelineConfig& pipeline_config() const { return pipeline_cfg_; }
  std::uint16_t status_bits() const { return status_bits_.load(); }
  void set_status_bit(std::uint16_t bit, bool on);
  FaultCounters& faults() { return faults_; }

  // The one-line status, as printed by run(). Writes at most cap bytes; no allocation.
  int format_status(char* buf, int cap) const;

 private:
  void handle_camera_error(hal::Status s, std::uint64_t now_us);
  void publish(std::uint64_t now_us);

  struct Buffers;
  const Config* cfg_ = nullptr;
  std::unique_ptr<Config> cfg_copy_;
  std::unique_ptr<hal::Clock> own_clock_;
  hal::Clock* clock_ = nullptr;
  std::unique_ptr<hal::StereoCamera> camera_;
  std::unique_ptr<hal::Watchdog> watchdog_;
  std::unique_ptr<Buffers> buf_;
  std::unique_ptr<fw::Pipeline> pipeline_;
  fw::PipelineConfig pipeline_cfg_;
  hal::CameraInfo cam_info_;
  fw::PipelineOutput out_;
  CountTotals totals_;
  FaultCounters faults_;
  std::uint32_t last_table_full_ = 0, last_bad_covariance_ = 0;  // the pipeline's counters at the last frame
  EventLog log_;
  BuildingIo io_;

  std::atomic<std::uint16_t> status_bits_{0};
  std::atomic<bool> relearn_requested_{false};
  std::atomic<bool> restart_requested_{false};

  Snapshot snap_;             // built by the vision thread, then published whole
  Seqlock<Snapshot> published_;

  std::uint64_t start_us_ = 0;
  std::uint64_t last_frame_us_ = 0;
  std::uint64_t reopen_at_us_ = 0;
  std::uint32_t backoff_ms_ = 250;
  bool camera_open_ = false;
  std::uint32_t frames_ = 0;
  std::uint32_t timeout_ms_ = 1000;
  // Frame-rate estimate over a sliding one-second window.
  std::uint64_t fps_window_start_us_ = 0;
  std::uint32_t fps_window_frames_ = 0;
  std::uint16_t fps_x100_ = 0;
};

// Peak resident set size of this process, kB (getrusage; no allocation).
std::uint64_t peak_rss_kb();

}  // namespace hc::app
