// app/io/console.cpp — console line editing and commands: help, status, counts, tracks, config, bg relearn, selftest, log, version, restart.
#include "io/console.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "appliance.hpp"
#include "io/register_map.hpp"
#include "version.hpp"

namespace hc::app::io {
namespace {

constexpr const char* kPrompt = "> ";
constexpr const char* kSiteRecord = "site.conf";

const char* skip_spaces(const char* p) {
  while (*p == ' ') ++p;
  return p;
}
// True when `line` is the command word `cmd` followed by the end or a space; *rest = arguments.
bool is_cmd(const char* line, const char* cmd, const char** rest) {
  const std::size_t n = std::strlen(cmd);
  if (std::strncmp(line, cmd, n) != 0 || (line[n] != '\0' && line[n] != ' ')) return false;
  *rest = skip_spaces(line + n);
  return true;
}

}  // namespace

Console::Console(Appliance& app, hal::SerialPort& port, hal::Storage* storage, const IoHealth& health,
                 ConsoleConfig cfg)
    : app_(app), port_(port), storage_(storage), health_(health), cfg_(std::move(cfg)),
      pending_(std::make_unique<Config>(app.config())) {}

void Console::out(const char* s) { (void)port_.write(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)); }

void Console::outf(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  if (n >= static_cast<int>(sizeof buf)) n = sizeof buf - 1;
  (void)port_.write(reinterpret_cast<const std::uint8_t*>(buf), static_cast<std::size_t>(n));
}

void Console::prompt() { out(awaiting_pin_ ? "PIN: " : kPrompt); }

void Console::banner() {
  outf("headcount %s console on board %s; type 'help'\n", hc::kVersionString, app_.config().get_str("board.name").c_str());
  prompt();
}

bool Console::poll(std::uint32_t timeout_ms) {
  std::uint8_t buf[256];
  std::size_t n = 0;
  const hal::Status s = port_.read(buf, sizeof buf, n, timeout_ms);
  if (s == hal::Status::timeout) return true;
  if (s != hal::Status::ok) return false;
  feed(buf, n);
  return true;
}

void Console::feed(const std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t c = p[i];
    const bool was_cr = last_cr_;
    last_cr_ = false;
    if (escape_ != 0 && c < 0x20) escape_ = 0;  // a control byte ends an unfinished sequence: CR, LF, Ctrl-C always act
    if (escape_ == 1) {  // ESC seen: '[' starts a CSI sequence, anything else ends it
      escape_ = c == '[' ? 2 : 0;
      continue;
    }
    if (escape_ == 2) {
      if (c >= 0x40 && c <= 0x7E) escape_ = 0;  // final byte
      continue;
    }
    if (c == '\r' || c == '\n') {
      if (c == '\n' && was_cr) continue;  // CR LF is one line end
      last_cr_ = c == '\r';
      if (cfg_.echo) out("\r\n");
      end_line();
      continue;
    }
    if (c == 0x08 || c == 0x7F) {
      if (len_ > 0 && !overflow_) {
        --len_;
        if (cfg_.echo) out("\b \b");
      }
      continue;
    }
    if (c == 0x15) {  // Ctrl-U
      len_ = 0;
      overflow_ = garbage_ = false;
      if (cfg_.echo) out("\r\033[K");
      continue;
    }
    if (c == 0x03) {  // Ctrl-C
      len_ = 0;
      overflow_ = garbage_ = false;
      awaiting_pin_ = false;
      out("^C\n");
      prompt();
      continue;
    }
    if (c == 0x1B) {
      escape_ = 1;
      continue;
    }
    std::uint8_t ch = c == '\t' ? ' ' : c;
    if (ch < 0x20 || ch > 0x7E) {
      garbage_ = true;
      continue;
    }
    if (len_ + 1 >= kLineBytes) {
      overflow_ = true;  // keep reading to the end of the line, then reject it whole
      continue;
    }
    line_[len_++] = static_cast<char>(ch);
    if (cfg_.echo) {
      const char e[2] = {awaiting_pin_ ? '*' : static_cast<char>(ch), '\0'};
      out(e);
    }
  }
}

void Console::end_line() {
  line_[len_] = '\0';
  const bool overflow = overflow_, garbage = garbage_;
  len_ = 0;
  overflow_ = garbage_ = false;
  if (overflow) {
    ++errors_;
    awaiting_pin_ = false;
    outf("error: line too long (at most %zu characters); ignored\n", kLineBytes - 1);
  } else if (garbage) {
    ++errors_;
    awaiting_pin_ = false;
    out("error: unreadable input (control or non-ASCII bytes); ignored; type 'help'\n");
  } else {
    execute(line_);
  }
  prompt();
}

bool Console::pin_ok() { return pin_until_us_ != 0 && app_.clock().now_us() < pin_until_us_; }

void Console::execute(const char* raw) {
  // Trim.
  const char* line = skip_spaces(raw);
  std::size_t n = std::strlen(line);
  while (n > 0 && line[n - 1] == ' ') --n;
  char buf[kLineBytes];
  std::memcpy(buf, line, n);
  buf[n] = '\0';

  if (awaiting_pin_) {
    awaiting_pin_ = false;
    if (cfg_.pin.empty() || cfg_.pin != buf) {
      ++errors_;
      app_.clock().sleep_us(1000000);  // slows down guessing
      out("error: wrong PIN; nothing changed\n");
      app_.log().add(app_.clock().now_us(), 'W', "console: wrong service PIN");
      return;
    }
    pin_until_us_ = app_.clock().now_us() + kPinIdleUs;
    out("PIN accepted\n");
    const std::string cmd = pending_command_;
    pending_command_.clear();
    execute(cmd.c_str());
    return;
  }
  if (buf[0] == '\0') return;
  ++commands_;
  if (pin_ok()) pin_until_us_ = app_.clock().now_us() + kPinIdleUs;
  const char* rest = nullptr;
  if (is_cmd(buf, "help", &rest)) {
    cmd_help();
  } else if (is_cmd(buf, "status", &rest)) {
    cmd_status();
  } else if (is_cmd(buf, "counts", &rest)) {
    cmd_counts();
  } else if (is_cmd(buf, "tracks", &rest)) {
    cmd_tracks();
  } else if (is_cmd(buf, "config", &rest)) {
    cmd_config(rest);
  } else if (is_cmd(buf, "bg", &rest)) {
    if (std::strcmp(rest, "relearn") == 0) {
      app_.request_relearn();
      out("ok: background relearn requested\n");
    } else {
      ++errors_;
      out("error: usage: bg relearn\n");
    }
  } else if (is_cmd(buf, "selftest", &rest)) {
    cmd_selftest();
  } else if (is_cmd(buf, "log", &rest)) {
    cmd_log();
  } else if (is_cmd(buf, "version", &rest)) {
    outf("headcount %s (firmware register %u, Modbus map %u) board %s\n", hc::kVersionString,
         static_cast<unsigned>(hc::kVersionMajor * 256 + hc::kVersionMinor), static_cast<unsigned>(kMapVersion),
         app_.config().get_str("board.name").c_str());
  } else if (is_cmd(buf, "restart", &rest)) {
    out("restarting the main loop (configuration files are read again)\n");
    app_.log().add(app_.clock().now_us(), 'I', "console: restart requested");
    app_.request_restart();
  } else {
    ++errors_;
    char word[32];
    std::size_t w = 0;
    while (buf[w] && buf[w] != ' ' && w + 1 < sizeof word) {
      word[w] = buf[w];
      ++w;
    }
    word[w] = '\0';
    outf("error: unknown command '%s'; type 'help'\n", word);
  }
}

void Console::cmd_help() {
  out("commands:\n"
      "  help                  this list\n"
      "  status                status line, status bits, fault counters\n"
      "  counts                in/out totals per count line, occupancy per zone\n"
      "  tracks                people tracked now (id, position in mm)\n"
      "  config show           every configuration value and where it came from\n"
      "  config set KEY VALUE  change a value (service PIN; applied after config save + restart)\n"
      "  config save           write the changes to the site file (service PIN)\n"
      "  bg relearn            learn the background again (empty the scene first)\n"
      "  selftest              check camera, storage, GPIO, Modbus\n"
      "  log                   recent events and faults\n"
      "  version               firmware and register map version\n"
      "  restart               restart the main loop\n");
}

void Console::cmd_status() {
  // Built from the published snapshot (Appliance::format_status() reads the vision thread's
  // working copy, which only that thread may touch).
  const Snapshot s = app_.snapshot();
  const fw::PipelineConfig& pc = app_.pipeline_config();
  outf("frame=%u fps=%u.%02u tracked=%u", s.frames, s.fps_x100 / 100u, s.fps_x100 % 100u, s.people_tracked);
  for (int i = 0; i < s.n_lines; ++i) outf(" %s:in=%u,out=%u", pc.lines[i].name, s.lines[i].in, s.lines[i].out);
  for (int i = 0; i < s.n_zones; ++i) outf(" %s:occ=%u", pc.zones[i].name, s.zone_occupancy[i]);
  outf(" peak_rss_kb=%llu\n", static_cast<unsigned long long>(s.peak_rss_kb));
  outf("status bits 0x%04x:%s%s%s%s%s%s\n", s.status_bits, (s.status_bits & kStatusRunning) ? " running" : "",
       (s.status_bits & kStatusCameraFault) ? " camera-fault" : "", (s.status_bits & kStatusDegraded) ? " degraded" : "",
       (s.status_bits & kStatusConfigError) ? " config-error" : "",
       (s.status_bits & kStatusStorageFault) ? " storage-fault" : "",
       (s.status_bits & kStatusBackgroundLearning) ? " background-learning" : "");
  const FaultCounters& f = s.faults;
  outf("uptime_s=%u frames=%u camera_timeouts=%u camera_disconnects=%u camera_reopens=%u frames_dropped=%u "
       "pipeline_overruns=%u measurements_dropped=%u\n",
       s.uptime_s, s.frames, f.camera_timeouts, f.camera_disconnects, f.camera_reopens, f.frames_dropped,
       f.pipeline_overruns, f.measurements_dropped);
  outf("tracks_not_started=%u tracks_bad_covariance=%u label_overflow_frames=%u\n", f.tracks_not_started,
       f.tracks_bad_covariance, f.label_overflow_frames);
  outf("storage_errors=%u pulses_lost=%u gpio_errors=%u modbus_clients=%u modbus_refused=%u modbus_served=%u "
       "modbus_bad_frames=%u modbus_slow_readers=%u modbus_accept_failures=%u modbus_idle_closed=%u console_errors=%u\n",
       f.storage_errors, health_.pulses_lost.load(), health_.gpio_errors.load(), health_.modbus_clients.load(),
       f.modbus_refused, health_.modbus_served.load(), f.modbus_bad_frames, f.modbus_slow_readers,
       f.modbus_accept_failures, f.modbus_idle_closed, errors_);
}

void Console::cmd_counts() {
  const Snapshot s = app_.snapshot();
  const fw::PipelineConfig& pc = app_.pipeline_config();
  if (s.n_lines == 0) out("no count lines configured\n");
  for (int i = 0; i < s.n_lines; ++i) outf("line %d %s in=%u out=%u\n", i, pc.lines[i].name, s.lines[i].in, s.lines[i].out);
  for (int i = 0; i < s.n_zones; ++i) outf("zone %d %s occupancy=%u\n", i, pc.zones[i].name, s.zone_occupancy[i]);
}

void Console::cmd_tracks() {
  const Snapshot s = app_.snapshot();
  outf("%u track(s) reported, %u people tracked\n", s.n_tracks, s.people_tracked);
  for (int i = 0; i < s.n_tracks; ++i) {
    const fw::TrackReport& t = s.tracks[i];
    outf("  id=%u x_mm=%d y_mm=%d z_mm=%d height_mm=%d\n", t.id, t.pos.x_mm, t.pos.y_mm, t.pos.z_mm, t.height_mm);
  }
}

void Console::cmd_log() {
  static constexpr int kMax = EventLog::kEntries;
  std::unique_ptr<EventLog::Entry[]> entries(new EventLog::Entry[kMax]);
  const int n = app_.log().copy_out(entries.get(), kMax);
  if (n == 0) out("log is empty\n");
  for (int i = 0; i < n; ++i) {
    const EventLog::Entry& e = entries[i];
    outf("%10.3f s %c %s\n", static_cast<double>(e.t_us) / 1e6, e.level, e.text);
  }
  const std::uint32_t lost = app_.log().overwritten();
  if (lost) outf("(%u older entries overwritten)\n", lost);
}

void Console::cmd_selftest() {
  const Snapshot s = app_.snapshot();
  int failed = 0;
  auto check = [&](bool ok, const char* what, const char* detail) {
    outf("%s %-10s %s\n", ok ? "PASS" : "FAIL", what, detail);
    if (!ok) ++failed;
  };
  check(!(s.status_bits & kStatusCameraFault) && s.frames > 0, "camera",
        (s.status_bits & kStatusCameraFault) ? "camera fault (see log)" : "frames arriving");
  check(!(s.status_bits & kStatusConfigError), "config", "no configuration error");
  bool storage_ok = false;
  if (storage_) {
    static const std::uint8_t kProbe[8] = {'s', 'e', 'l', 'f', 't', 'e', 's', 't'};
    std::uint8_t back[16];
    std::size_t n = 0;
    storage_ok = storage_->write_record("selftest", kProbe, sizeof kProbe) == hal::Status::ok &&
                 storage_->read_record("selftest", back, sizeof back, n) == hal::Status::ok && n == sizeof kProbe &&
                 std::memcmp(back, kProbe, n) == 0;
  }
  check(storage_ok && !(s.status_bits & kStatusStorageFault), "storage",
        storage_ ? (storage_ok ? "record written and read back" : "write/read-back failed") : "no storage configured");
  check(health_.gpio_ok.load() && health_.gpio_errors.load() == 0, "gpio",
        health_.gpio_ok.load() ? "outputs open" : "GPIO bank failed to open");
  const bool tcp_wanted = app_.config().get_int("modbus.tcp.port") != 0;
  const bool rtu_wanted = !app_.config().get_str("modbus.rtu.device").empty();
  check((!tcp_wanted || health_.modbus_tcp.load()) && (!rtu_wanted || health_.modbus_rtu.load()), "modbus",
        tcp_wanted || rtu_wanted ? "configured servers running" : "no server configured");
  outf("selftest: %s (%d failed)\n", failed ? "FAILED" : "passed", failed);
}

void Console::cmd_config(const char* args) {
  const char* rest = nullptr;
  if (is_cmd(args, "show", &rest)) {
    const std::string text = app_.config().dump();
    (void)port_.write(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    for (const auto& [k, v] : changes_) outf("(pending) %s = %s\n", k.c_str(), v.c_str());
    return;
  }
  const bool is_set = is_cmd(args, "set", &rest);
  const bool is_save = !is_set && is_cmd(args, "save", &rest);
  if (!is_set && !is_save) {
    ++errors_;
    out("error: usage: config show | config set KEY VALUE | config save\n");
    return;
  }
  if (is_set) {
    const char* sp = std::strchr(rest, ' ');
    if (*rest == '\0' || !sp) {
      ++errors_;
      out("error: usage: config set KEY VALUE\n");
      return;
    }
  }
  if (cfg_.pin.empty()) {
    ++errors_;
    out("error: configuration changes are disabled on this unit (console.pin is empty)\n");
    return;
  }
  if (!pin_ok()) {
    pending_command_ = std::string("config ") + args;
    awaiting_pin_ = true;
    out("service PIN required\n");
    return;
  }
  if (is_save) {
    config_save();
    return;
  }
  const char* sp = std::strchr(rest, ' ');
  config_set(std::string(rest, static_cast<std::size_t>(sp - rest)), skip_spaces(sp));
}

void Console::config_set(const std::string& key, const std::string& value) {
  std::string err;
  if (!pending_->set(key, value, Origin{"console", 0}, err)) {
    ++errors_;
    outf("error: %s; nothing changed\n", err.c_str());
    return;
  }
  for (auto& kv : changes_) {
    if (kv.first == key) {
      kv.second = value;
      outf("ok: %s = %s (pending: 'config save', then 'restart' to apply)\n", key.c_str(), value.c_str());
      return;
    }
  }
  changes_.emplace_back(key, value);
  outf("ok: %s = %s (pending: 'config save', then 'restart' to apply)\n", key.c_str(), value.c_str());
  app_.log().add(app_.clock().now_us(), 'I', "console: config set %.40s", key.c_str());
}

void Console::config_save() {
  if (!storage_) {
    ++errors_;
    out("error: no storage configured (storage.dir is empty); nothing saved\n");
    return;
  }
  if (changes_.empty()) {
    out("nothing to save (no 'config set' since start)\n");
    return;
  }
  // Merge into the existing site file: read it, overlay the changes, write it back atomically.
  Config site(app_.config().schema());
  std::string err;
  std::vector<std::uint8_t> buf(64 * 1024);
  std::size_t n = 0;
  const hal::Status rs = storage_->read_record(kSiteRecord, buf.data(), buf.size(), n);
  if (rs == hal::Status::ok &&
      !site.load_text(std::string(reinterpret_cast<const char*>(buf.data()), n), cfg_.save_path, err)) {
    ++errors_;
    outf("error: the saved site file is unreadable (%s); nothing saved\n", err.c_str());
    return;
  }
  for (const auto& [k, v] : changes_) {
    if (!site.set(k, v, Origin{"console", 0}, err)) {
      ++errors_;
      outf("error: %s; nothing saved\n", err.c_str());
      return;
    }
  }
  const std::string text = "# written by the headcount console 'config save'\n" + site.to_file_text();
  const hal::Status ws =
      storage_->write_record(kSiteRecord, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  if (ws != hal::Status::ok) {
    ++errors_;
    outf("error: writing %s failed: %s\n", cfg_.save_path.c_str(), hal::to_string(ws));
    return;
  }
  outf("saved %zu change(s) to %s; run headcount with --config %s, then 'restart'\n", changes_.size(),
       cfg_.save_path.c_str(), cfg_.save_path.c_str());
  app_.log().add(app_.clock().now_us(), 'I', "console: config saved (%zu changes)", changes_.size());
  changes_.clear();
}

}  // namespace hc::app::io
