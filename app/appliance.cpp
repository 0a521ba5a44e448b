// app/appliance.cpp — the appliance main loop: camera -> pipeline -> totals -> building interfaces.
#include "appliance.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

#include "drivers_factory.hpp"
#include "linux/linux_clock.hpp"
#include "pipeline_config.hpp"

namespace hc::app {

namespace {
constexpr std::uint32_t kGrabSliceMs = 100;    // grab() bound, so the loop notices a stop request
constexpr std::uint32_t kMaxBackoffMs = 8000;  // camera reopen backoff ceiling
constexpr std::uint32_t kMinBackoffMs = 250;
}  // namespace

// Frame buffers sized at compile time by the board profile.
struct Appliance::Buffers {
  fw::StaticImage<std::uint8_t, hc::cap::kMaxWidth, hc::cap::kMaxHeight, 3> left, right;
  hal::StereoFrame frame;
};

std::uint64_t peak_rss_kb() {
  rusage ru{};
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return static_cast<std::uint64_t>(ru.ru_maxrss);
}

Appliance::Appliance() = default;
Appliance::~Appliance() { shutdown(); }

void Appliance::set_status_bit(std::uint16_t bit, bool on) {
  if (on) {
    status_bits_.fetch_or(bit);
  } else {
    status_bits_.fetch_and(static_cast<std::uint16_t>(~bit));
  }
}

bool Appliance::init(const Config& cfg, std::string& err, std::unique_ptr<hal::StereoCamera> camera,
                     hal::Clock* clock) {
  cfg_copy_ = std::make_unique<Config>(cfg);
  cfg_ = cfg_copy_.get();
  if (clock) {
    clock_ = clock;
  } else {
    own_clock_ = std::make_unique<drivers::LinuxClock>();
    clock_ = own_clock_.get();
  }
  camera_ = camera ? std::move(camera) : make_camera(*cfg_, *clock_, err);
  if (!camera_) return false;
  watchdog_ = make_watchdog(*cfg_, err);
  if (!watchdog_) return false;
  timeout_ms_ = static_cast<std::uint32_t>(cfg_->get_int("camera.timeout_ms"));

  // A camera that is absent at power-up is a fault, not a reason to refuse to start: the
  // appliance comes up with the camera-fault bit set (Modbus, relay, console) and keeps reopening.
  // Anything else wrong with it (bad format, bad arguments) is a configuration error.
  hal::Status s = camera_->open();
  const bool absent = s == hal::Status::no_device || s == hal::Status::io_error || s == hal::Status::timeout;
  if (s != hal::Status::ok && !absent) {
    err = std::string("camera '") + camera_->name() + "': open failed: " + hal::to_string(s);
    return false;
  }
  camera_open_ = s == hal::Status::ok;
  hal::Status si = camera_->info(cam_info_);
  if (si != hal::Status::ok && !camera_open_) {
    cam_info_ = camera_info_from_config(*cfg_);  // the geometry the board says until the camera appears
    si = hal::Status::ok;
  }
  if (si != hal::Status::ok) {
    err = std::string("camera '") + camera_->name() + "': no geometry: " + hal::to_string(si);
    return false;
  }
  if (cam_info_.width > hc::cap::kMaxWidth || cam_info_.height > hc::cap::kMaxHeight) {
    err = "camera delivers " + std::to_string(cam_info_.width) + "x" + std::to_string(cam_info_.height) +
          " but this board's buffers hold at most " + std::to_string(hc::cap::kMaxWidth) + "x" +
          std::to_string(hc::cap::kMaxHeight);
    return false;
  }
  buf_ = std::make_unique<Buffers>();
  if (!buf_->left.resize(cam_info_.width, cam_info_.height) || !buf_->right.resize(cam_info_.width, cam_info_.height)) {
    err = "camera size out of range";
    return false;
  }
  const std::uint32_t bpp = hal::bytes_per_pixel(cam_info_.format);
  auto setup = [&](hal::ImageBuffer& b, std::uint8_t* data) {
    b.data = data;
    b.capacity_bytes = static_cast<std::uint32_t>(decltype(buf_->left)::capacity());
    b.width = cam_info_.width;
    b.height = cam_info_.height;
    b.stride_bytes = cam_info_.width * bpp;
    b.format = cam_info_.format;
  };
  setup(buf_->frame.left, buf_->left.view().data);
  setup(buf_->frame.right, buf_->right.view().data);

  if (!make_pipeline_config(*cfg_, cam_info_, pipeline_cfg_, err)) return false;
  pipeline_ = std::make_unique<fw::Pipeline>();
  fw::PipelineStatus ps = pipeline_->init(pipeline_cfg_);
  if (ps != fw::PipelineStatus::ok) {
    err = "vision pipeline rejected the configuration (code " + std::to_string(static_cast<int>(ps)) + ")";
    return false;
  }
  totals_.set_line_count(pipeline_cfg_.n_lines);

  start_us_ = clock_->now_us();
  last_frame_us_ = start_us_;
  fps_window_start_us_ = start_us_;
  if (!io_.init(*cfg_, *this, err)) return false;
  s = watchdog_->start(static_cast<std::uint32_t>(cfg_->get_int("watchdog.timeout_ms")));
  if (s != hal::Status::ok && s != hal::Status::not_supported) {
    err = std::string("watchdog '") + watchdog_->name() + "': " + hal::to_string(s);
    return false;
  }
  set_status_bit(kStatusRunning, true);
  log_.add(start_us_, 'I', "started: camera %s %ux%u", camera_->name(), cam_info_.width, cam_info_.height);
  if (!camera_open_) {
    set_status_bit(kStatusCameraFault, true);
    ++faults_.camera_disconnects;
    backoff_ms_ = kMinBackoffMs;
    reopen_at_us_ = start_us_ + static_cast<std::uint64_t>(backoff_ms_) * 1000u;
    log_.add(start_us_, 'E', "camera fault: %s at start; reopening with backoff", hal::to_string(s));
  }
  publish(start_us_);
  return true;
}

void Appliance::handle_camera_error(hal::Status s, std::uint64_t now_us) {
  // Stalled once waiting one more grab slice would pass camera.timeout_ms: a stall is then
  // reported within camera.timeout_ms of the last frame, not a slice later.
  const bool stalled =
      now_us - last_frame_us_ + kGrabSliceMs * 1000u > static_cast<std::uint64_t>(timeout_ms_) * 1000u;
  if (s == hal::Status::timeout && !stalled) return;
  if (!(status_bits_.load() & kStatusCameraFault)) {
    set_status_bit(kStatusCameraFault, true);
    if (s == hal::Status::timeout) {
      ++faults_.camera_timeouts;
    } else {
      ++faults_.camera_disconnects;
    }
    log_.add(now_us, 'E', "camera fault: %s (no frame for %llu ms)", hal::to_string(s),
             static_cast<unsigned long long>((now_us - last_frame_us_) / 1000u));
    backoff_ms_ = kMinBackoffMs;
    reopen_at_us_ = now_us;
  }
  // Reopen with exponential backoff while the camera is gone.
  if (now_us >= reopen_at_us_) {
    camera_->close();
    camera_open_ = false;
    ++faults_.camera_reopens;
    if (camera_->open() == hal::Status::ok) {
      hal::CameraInfo now_info;
      if (camera_->info(now_info) == hal::Status::ok &&
          (now_info.width != cam_info_.width || now_info.height != cam_info_.height || now_info.format != cam_info_.format)) {
        // The pipeline's buffers were set up for another geometry: keep the fault, say why.
        log_.add(now_us, 'E', "camera reopened at %ux%u, expected %ux%u: check camera.width/height", now_info.width,
                 now_info.height, cam_info_.width, cam_info_.height);
        camera_->close();
      } else {
        camera_open_ = true;
      }
    }
    reopen_at_us_ = now_us + static_cast<std::uint64_t>(backoff_ms_) * 1000u;
    backoff_ms_ = backoff_ms_ * 2 > kMaxBackoffMs ? kMaxBackoffMs : backoff_ms_ * 2;
  }
}

StepResult Appliance::step() {
  if (relearn_requested_.exchange(false)) {
    pipeline_->relearn_background();
    log_.add(clock_->now_us(), 'I', "background relearn requested");
  }
  hal::Status s = camera_open_ ? camera_->grab(buf_->frame, kGrabSliceMs) : hal::Status::no_device;
  std::uint64_t now = clock_->now_us();
  if (s == hal::Status::end_of_stream) return StepResult::end_of_stream;
  if (s != hal::Status::ok) {
    handle_camera_error(s, now);
    if (!camera_open_ || s != hal::Status::timeout) clock_->sleep_us(10000);  // do not spin on a dead camera
    publish(now);
    (void)watchdog_->kick();
    return StepResult::no_frame;
  }
  if (status_bits_.load() & kStatusCameraFault) {
    set_status_bit(kStatusCameraFault, false);
    pipeline_->reset_tracks();
    log_.add(now, 'I', "camera back after %llu ms; tracks reset, counts kept",
             static_cast<unsigned long long>((now - last_frame_us_) / 1000u));
  }
  last_frame_us_ = now;
  faults_.frames_dropped += buf_->frame.dropped;

  fw::FrameIn in;
  const int ch = static_cast<int>(hal::bytes_per_pixel(cam_info_.format));
  in.left = fw::ImageView<const std::uint8_t>{buf_->frame.left.data, cam_info_.width, cam_info_.height,
                                              static_cast<int>(buf_->frame.left.stride_bytes), ch};
  in.right = fw::ImageView<const std::uint8_t>{buf_->frame.right.data, cam_info_.width, cam_info_.height,
                                               static_cast<int>(buf_->frame.right.stride_bytes), ch};
  in.timestamp_us = buf_->frame.timestamp_us;
  pipeline_->step(in, out_, &drivers::monotonic_now_us);
  totals_.apply(out_);
  faults_.measurements_dropped += out_.dropped_measurements;
  {  // the pipeline's counters are since its init (or reset): add what they grew by
    const fw::PipelineDiagnostics d = pipeline_->diagnostics();
    const auto grew = [](std::uint32_t now_v, std::uint32_t& last) {
      const std::uint32_t g = now_v >= last ? now_v - last : now_v;
      last = now_v;
      return g;
    };
    faults_.tracks_not_started += grew(d.track_table_full, last_table_full_);
    faults_.tracks_bad_covariance += grew(d.bad_covariance, last_bad_covariance_);
    faults_.label_overflow_frames += d.label_overflow_px > 0 || d.dropped_regions > 0;
  }
  set_status_bit(kStatusBackgroundLearning, out_.background_learning);
  ++frames_;
  ++fps_window_frames_;
  if (now - fps_window_start_us_ >= 1000000u) {
    fps_x100_ = static_cast<std::uint16_t>(
        static_cast<std::uint64_t>(fps_window_frames_) * 100000000u / (now - fps_window_start_us_));
    fps_window_start_us_ = now;
    fps_window_frames_ = 0;
  }
  publish(now);
  io_.after_frame(snap_, out_);
  (void)watchdog_->kick();
  return StepResult::frame;
}

void Appliance::publish(std::uint64_t now_us) {
  Snapshot& s = snap_;
  s.status_bits = status_bits_.load();
  s.uptime_s = static_cast<std::uint32_t>((now_us - start_us_) / 1000000u);
  s.frames = frames_;
  s.fps_x100 = fps_x100_;
  s.people_tracked = static_cast<std::uint16_t>(out_.people_tracked);
  s.n_lines = static_cast<std::uint8_t>(pipeline_cfg_.n_lines);
  s.n_zones = static_cast<std::uint8_t>(pipeline_cfg_.n_zones);
  for (int i = 0; i < hc::cap::kMaxLines; ++i) s.lines[i] = totals_.line(i);
  for (int i = 0; i < hc::cap::kMaxZones; ++i) s.zone_occupancy[i] = out_.zone_occupancy[i];
  s.n_tracks = 0;
  for (int i = 0; i < out_.n_tracks; ++i) {
    if (out_.tracks[i].reported) s.tracks[s.n_tracks++] = out_.tracks[i];
  }
  s.faults = faults_;
  s.peak_rss_kb = peak_rss_kb();
  published_.store(s);
}

Snapshot Appliance::snapshot() const { return published_.load(); }

int Appliance::format_status(char* buf, int cap) const {
  const Snapshot& s = snap_;
  int n = std::snprintf(buf, static_cast<std::size_t>(cap), "frame=%u fps=%u.%02u tracked=%u", s.frames,
                        s.fps_x100 / 100u, s.fps_x100 % 100u, s.people_tracked);
  for (int i = 0; i < s.n_lines && n < cap; ++i) {
    n += std::snprintf(buf + n, static_cast<std::size_t>(cap - n), " %s:in=%u,out=%u", pipeline_cfg_.lines[i].name,
                       s.lines[i].in, s.lines[i].out);
  }
  for (int i = 0; i < s.n_zones && n < cap; ++i) {
    n += std::snprintf(buf + n, static_cast<std::size_t>(cap - n), " %s:occ=%u", pipeline_cfg_.zones[i].name,
                       s.zone_occupancy[i]);
  }
  if (n < cap) {
    n += std::snprintf(buf + n, static_cast<std::size_t>(cap - n), " status=0x%02x%s%s peak_rss_kb=%llu",
                       s.status_bits, (s.status_bits & kStatusCameraFault) ? " CAMERA-FAULT" : "",
                       (s.status_bits & kStatusBackgroundLearning) ? " LEARNING" : "",
                       static_cast<unsigned long long>(s.peak_rss_kb));
  }
  return n < cap ? n : cap - 1;
}

int Appliance::run(const std::atomic<bool>& stop) {
  const std::uint64_t max_frames = static_cast<std::uint64_t>(cfg_->get_int("run.frames"));
  const bool show = cfg_->get_bool("status.enabled");
  const std::uint64_t interval_us = static_cast<std::uint64_t>(cfg_->get_int("status.interval_ms")) * 1000u;
  const bool tty = isatty(STDERR_FILENO) == 1;
  std::uint64_t next_status_us = clock_->now_us();
  char line[512];
  while (!stop.load() && !restart_requested_.load()) {
    StepResult r = step();
    if (r == StepResult::end_of_stream) break;
    const std::uint64_t now = clock_->now_us();
    const bool done = max_frames != 0 && frames_ >= max_frames;
    if (show && (now >= next_status_us || done)) {
      format_status(line, sizeof line);
      std::fprintf(stderr, tty ? "\r%s\033[K" : "%s\n", line);
      std::fflush(stderr);
      next_status_us = now + interval_us;
    }
    if (done) break;
  }
  if (show && tty) std::fputc('\n', stderr);
  return 0;
}

void Appliance::shutdown() {
  if (!cfg_) return;
  set_status_bit(kStatusRunning, false);
  io_.shutdown();
  if (watchdog_) watchdog_->stop();
  if (camera_ && camera_open_) camera_->close();
  camera_open_ = false;
  cfg_ = nullptr;
}

}  // namespace hc::app
