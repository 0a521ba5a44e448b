// app/io/building_io.cpp — wires Modbus, GPIO, console and persisted totals to the appliance; owns their threads.
#include "io/building_io.hpp"

#include <pthread.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "appliance.hpp"
#include "fake/fake_backends.hpp"
#include "gpio/gpiod_bank.hpp"
#include "io/console.hpp"
#include "io/gpio_outputs.hpp"
#include "io/modbus_server.hpp"
#include "io/persist.hpp"
#include "io/register_map.hpp"
#include "linux/file_storage.hpp"
#include "linux/tty_serial.hpp"
#include "null/null_backends.hpp"
#include "seqlock.hpp"

namespace hc::app {
namespace {

constexpr std::uint32_t kSliceMs = 100;                // thread stop latency
constexpr std::uint64_t kAliveWindowUs = 2500000;      // main loop counts as running if it published this recently
constexpr std::uint64_t kGpioMaxSleepUs = 20000;

struct PersistState {
  std::uint16_t n_lines = 0;
  LineTotals lines[hc::cap::kMaxLines];
  std::uint32_t resets = 0;  // bumps on every reset, so a reset to equal values is still saved
};

// The worker threads pace themselves in real time; app->clock() only timestamps. (A test's
// FakeClock then stays where the test put it instead of racing ahead with every sleep.)
void pause_us(std::uint64_t us) { std::this_thread::sleep_for(std::chrono::microseconds(us)); }

bool parse_hhmm(const std::string& s, std::uint16_t& minute) {
  if (s.size() != 5 || s[2] != ':') return false;
  for (int i : {0, 1, 3, 4}) {
    if (s[static_cast<std::size_t>(i)] < '0' || s[static_cast<std::size_t>(i)] > '9') return false;
  }
  const int h = (s[0] - '0') * 10 + (s[1] - '0');
  const int m = (s[3] - '0') * 10 + (s[4] - '0');
  if (h > 23 || m > 59) return false;
  minute = static_cast<std::uint16_t>(h * 60 + m);
  return true;
}

// Did the time of day pass `target` going from `prev` to `now` (seconds of day, wrapping at midnight)?
bool crossed(std::int32_t prev, std::int32_t now, std::int32_t target) {
  if (prev < 0 || now < 0 || prev == now) return false;
  if (now > prev) return prev < target && target <= now;
  return target > prev || target <= now;
}

}  // namespace

struct BuildingIo::Impl : io::SnapshotSource {
  Appliance* app = nullptr;
  io::RegisterMap map;
  io::IoHealth health;
  std::unique_ptr<io::ModbusServer> modbus;
  std::unique_ptr<hal::GpioBank> gpio;
  std::unique_ptr<io::GpioOutputs> outputs;
  std::unique_ptr<hal::Storage> storage;
  std::unique_ptr<io::CounterStore> store;
  std::unique_ptr<hal::SerialPort> console_port;
  std::unique_ptr<io::Console> console;
  std::thread gpio_thread, persist_thread, console_thread;
  std::atomic<bool> stop{false};
  Seqlock<PersistState> persist_state;
  PersistState state;  // vision thread's copy
  std::atomic<bool> storage_fault{false};
  std::atomic<std::uint32_t> storage_errors{0};
  std::atomic<bool> force_save{false};
  std::uint64_t interval_us = 60000000;
  bool console_is_stdio = false;
  std::int32_t last_sod = -1;
  std::uint32_t last_uptime_s = 0xFFFFFFFFu;
  std::uint32_t saved_resets = 0;

  Snapshot snapshot() const override { return app->snapshot(); }
  std::uint64_t now_us() const override { return app->clock().now_us(); }

  void save_now(const PersistState& s) {
    const hal::Status st = store->save(s.lines, s.n_lines);
    health.last_save.store(static_cast<std::int8_t>(st));
    if (st == hal::Status::ok) {
      health.saves.fetch_add(1);
      if (storage_fault.exchange(false)) app->log().add(app->clock().now_us(), 'I', "storage: counters saved again");
    } else {
      storage_errors.fetch_add(1);
      if (!storage_fault.exchange(true))
        app->log().add(app->clock().now_us(), 'E', "storage: saving counters failed: %s", hal::to_string(st));
    }
  }

  void persist_loop() {
    PersistState last = persist_state.load();
    saved_resets = last.resets;
    std::uint64_t next = app->clock().now_us() + interval_us;
    while (!stop.load()) {
      pause_us(kSliceMs * 1000u);
      const std::uint64_t now = app->clock().now_us();
      if (now < next && !force_save.load()) continue;
      next = now + interval_us;
      force_save.store(false);
      const PersistState cur = persist_state.load();
      bool changed = cur.n_lines != last.n_lines || cur.resets != last.resets;
      for (int i = 0; i < cur.n_lines && !changed; ++i)
        changed = cur.lines[i].in != last.lines[i].in || cur.lines[i].out != last.lines[i].out;
      if (!changed && !storage_fault.load()) continue;  // nothing new: spare the flash
      save_now(cur);
      if (!storage_fault.load()) last = cur;
    }
  }

  void gpio_loop() {
    std::uint32_t last_uptime = 0xFFFFFFFFu;
    std::uint32_t last_frames = 0;
    std::uint64_t last_change_us = app->clock().now_us();
    std::uint64_t next_snap_us = 0;
    bool alive = true;
    while (!stop.load()) {
      const std::uint64_t now = app->clock().now_us();
      if (now >= next_snap_us) {
        const Snapshot s = app->snapshot();
        if (s.uptime_s != last_uptime || s.frames != last_frames) last_change_us = now;
        last_uptime = s.uptime_s;
        last_frames = s.frames;
        alive = now - last_change_us < kAliveWindowUs;
        next_snap_us = now + 250000;
      }
      const std::uint16_t bits = app->status_bits();
      const bool healthy = (bits & kStatusRunning) && alive &&
                           !(bits & (kStatusCameraFault | kStatusConfigError | kStatusStorageFault));
      std::uint64_t wake = outputs->step(now, healthy, alive);
      health.pulses_lost.store(outputs->overflows());
      health.gpio_errors.store(outputs->set_errors());
      const std::uint64_t now2 = app->clock().now_us();
      std::uint64_t sleep = wake > now2 ? wake - now2 : 0;
      if (sleep > kGpioMaxSleepUs) sleep = kGpioMaxSleepUs;
      if (sleep < 200) sleep = 200;
      pause_us(sleep);
    }
    outputs->safe_state();
  }

  void console_loop() {
    console->banner();
    while (!stop.load()) {
      if (console->poll(kSliceMs)) continue;
      if (console_is_stdio) return;  // stdin closed (EOF, /dev/null): stop reading quietly
      // A tty that hung up: reopen it once a second (a technician plugging a cable back in).
      console_port->close();
      while (!stop.load()) {
        pause_us(1000000);
        if (console_port->open() == hal::Status::ok) break;
      }
      if (!stop.load()) console->banner();
    }
  }

  bool config_error(const std::string& what) {
    app->set_status_bit(kStatusConfigError, true);
    app->log().add(app->clock().now_us(), 'E', "%.90s", what.c_str());
    std::fprintf(stderr, "headcount: %s\n", what.c_str());
    return true;
  }
};

BuildingIo::BuildingIo() = default;
BuildingIo::~BuildingIo() { shutdown(); }

bool BuildingIo::init(const Config& cfg, Appliance& app, std::string& err) {
  shutdown();
  impl_ = new Impl;
  Impl& m = *impl_;
  m.app = &app;
  const fw::PipelineConfig& pc = app.pipeline_config();

  // Register map and counter resets.
  io::RegisterMapConfig rc;
  rc.unlock_code = static_cast<std::uint16_t>(cfg.get_int("modbus.unlock_code"));
  rc.word_order = cfg.get_str("modbus.word_order") == "low_first" ? io::WordOrder::low_first : io::WordOrder::high_first;
  rc.midnight_reset = cfg.get_bool("counters.midnight_reset");
  if (!parse_hhmm(cfg.get_str("counters.reset_time"), rc.reset_minute)) {
    err = "key 'counters.reset_time': expected HH:MM (00:00..23:59), got '" + cfg.get_str("counters.reset_time") + "'";
    return false;
  }
  m.map.configure(rc);
  m.last_sod = app.clock().local_seconds_of_day();  // also loads the time zone now, not on the vision thread

  // Storage and restored totals.
  const std::string dir = cfg.get_str("storage.dir");
  if (dir.empty()) {
    m.storage = std::make_unique<drivers::NullStorage>();
  } else {
    m.storage = std::make_unique<drivers::FileStorage>(dir);
  }
  m.store = std::make_unique<io::CounterStore>(*m.storage);
  m.interval_us = static_cast<std::uint64_t>(cfg.get_real("storage.interval_s") * 1e6);
  if (m.storage->open() != hal::Status::ok) {
    m.storage_fault.store(true);
    app.set_status_bit(kStatusStorageFault, true);
    app.log().add(app.clock().now_us(), 'E', "storage: cannot use directory %.60s", dir.c_str());
    std::fprintf(stderr, "headcount: storage: cannot use directory '%s'; counters will not survive a restart\n", dir.c_str());
  } else {
    m.health.storage_ok.store(true);
    const io::CounterStore::LoadResult lr = m.store->load();
    if (lr.corrupt > 0) {
      m.storage_fault.store(true);
      app.set_status_bit(kStatusStorageFault, true);
      for (int slot = 0; slot < 2; ++slot) {
        const hal::Status s = lr.slot_status[slot];
        if (s != hal::Status::ok && s != hal::Status::no_device)
          app.log().add(app.clock().now_us(), 'E', "storage: counter record %s unusable (%s)%s", io::kRecordNames[slot],
                        hal::to_string(s), lr.found ? "; using the other one" : "; counts start from zero");
      }
      m.force_save.store(true);  // overwrite the damaged slot at once
    }
    if (lr.found) {
      const int n = lr.record.n_lines < pc.n_lines ? lr.record.n_lines : pc.n_lines;
      for (int i = 0; i < n; ++i) app.totals().line(i) = lr.record.lines[i];
      app.log().add(app.clock().now_us(), 'I', "counters restored from record #%u", lr.record.seq);
    }
  }
  m.state.n_lines = static_cast<std::uint16_t>(pc.n_lines);
  for (int i = 0; i < hc::cap::kMaxLines; ++i) m.state.lines[i] = app.totals().line(i);
  m.persist_state.store(m.state);

  // GPIO: bank index order = pulse lines (line order, in then out), relay, LED.
  io::GpioOutputsConfig gc;
  std::vector<unsigned> offsets;
  auto add_line = [&](std::int64_t off) -> int {
    if (off < 0) return -1;
    offsets.push_back(static_cast<unsigned>(off));
    return static_cast<int>(offsets.size()) - 1;
  };
  const std::vector<std::string> pulse_names = cfg.instances("gpio.pulse");
  for (const std::string& name : pulse_names) {
    bool found = false;
    for (int i = 0; i < pc.n_lines; ++i) found = found || name == pc.lines[i].name;
    if (!found) {
      err = "gpio.pulse." + name + ": there is no count line named '" + name + "' (line." + name + ".* keys)";
      return false;
    }
  }
  for (int i = 0; i < pc.n_lines; ++i) {
    const std::string base = std::string("gpio.pulse.") + pc.lines[i].name;
    bool wanted = false;
    for (const std::string& name : pulse_names) wanted = wanted || name == pc.lines[i].name;
    if (wanted) {
      gc.pulse_index[i][0] = add_line(cfg.get_int(base + ".in_offset"));
      gc.pulse_index[i][1] = add_line(cfg.get_int(base + ".out_offset"));
    }
  }
  gc.relay_index = add_line(cfg.get_int("gpio.fault_relay_offset"));
  gc.led_index = add_line(cfg.get_int("gpio.heartbeat_offset"));
  if (offsets.size() > static_cast<std::size_t>(hc::board::kMaxGpioLines)) {
    err = "gpio: " + std::to_string(offsets.size()) + " output lines configured, this board drives at most " +
          std::to_string(hc::board::kMaxGpioLines);
    return false;
  }
  gc.pulse_us = static_cast<std::uint32_t>(cfg.get_int("gpio.pulse_ms")) * 1000u;
  gc.gap_us = static_cast<std::uint32_t>(cfg.get_int("gpio.gap_ms")) * 1000u;
  const std::string gdrv = cfg.get_str("gpio.driver");
  const auto n_out = static_cast<std::uint32_t>(offsets.size());
  if (gdrv == "gpiod") {
    m.gpio = std::make_unique<drivers::GpiodBank>(cfg.get_str("gpio.chip"), offsets, cfg.get_bool("gpio.active_low"));
  } else if (gdrv == "fake") {
    m.gpio = std::make_unique<drivers::FakeGpio>(n_out, app.clock());
  } else {
    m.gpio = std::make_unique<drivers::NullGpio>(n_out);
  }
  if (m.gpio->open() != hal::Status::ok) {
    auto* g = dynamic_cast<drivers::GpiodBank*>(m.gpio.get());
    m.config_error(std::string("gpio: ") + (g ? g->error() : "cannot open") + "; outputs disabled");
    m.gpio = std::make_unique<drivers::NullGpio>(n_out);
  } else {
    m.health.gpio_ok.store(true);
  }
  m.outputs = std::make_unique<io::GpioOutputs>(*m.gpio, gc);

  // Modbus.
  m.modbus = std::make_unique<io::ModbusServer>(m.map, m);
  if (cfg.get_int("modbus.tcp.port") != 0) {
    io::TcpServerConfig tc;
    tc.bind = cfg.get_str("modbus.tcp.bind");
    tc.port = static_cast<int>(cfg.get_int("modbus.tcp.port"));
    tc.max_clients = static_cast<int>(cfg.get_int("modbus.tcp.max_clients"));
    tc.idle_timeout_s = static_cast<int>(cfg.get_int("modbus.tcp.idle_timeout_s"));
    std::string e;
    if (m.modbus->start_tcp(tc, e)) {
      m.health.modbus_tcp.store(true);
    } else {
      m.config_error(e);
    }
  }
  if (!cfg.get_str("modbus.rtu.device").empty()) {
    io::RtuServerConfig ru;
    ru.device = cfg.get_str("modbus.rtu.device");
    ru.baud = static_cast<int>(cfg.get_int("modbus.rtu.baud"));
    const std::string par = cfg.get_str("modbus.rtu.parity");
    ru.parity = par == "none" ? 'N' : (par == "odd" ? 'O' : 'E');
    ru.stop_bits = static_cast<int>(cfg.get_int("modbus.rtu.stop_bits"));
    ru.unit_id = static_cast<int>(cfg.get_int("modbus.unit_id"));
    std::string e;
    if (m.modbus->start_rtu(ru, e)) {
      m.health.modbus_rtu.store(true);
    } else {
      m.config_error(e);
    }
  }

  // Console.
  const std::string cdev = cfg.get_str("console.device");
  if (cdev != "none" && !cdev.empty()) {
    m.console_is_stdio = cdev == "stdio";
    m.console_port = std::make_unique<drivers::TtySerial>(cdev, static_cast<std::uint32_t>(cfg.get_int("console.baud")));
    if (m.console_port->open() != hal::Status::ok) {
      m.config_error("console: cannot open " + cdev);
      m.console_port.reset();
    } else {
      io::ConsoleConfig cc;
      cc.pin = cfg.get_str("console.pin");
      cc.echo = !m.console_is_stdio;
      cc.save_path = dir.empty() ? "(no storage)" : dir + "/site.conf";
      m.console = std::make_unique<io::Console>(app, *m.console_port, dir.empty() ? nullptr : m.storage.get(),
                                                m.health, cc);
    }
  }

  m.persist_thread = std::thread([&m] {
    pthread_setname_np(pthread_self(), "hc-persist");
    m.persist_loop();
  });
  m.gpio_thread = std::thread([&m] {
    pthread_setname_np(pthread_self(), "hc-gpio");
    m.gpio_loop();
  });
  if (m.console) {
    m.console_thread = std::thread([&m] {
      pthread_setname_np(pthread_self(), "hc-console");
      m.console_loop();
    });
  }
  return true;
}

void BuildingIo::after_frame(const Snapshot& snap, const fw::PipelineOutput& out) {
  if (!impl_) return;
  Impl& m = *impl_;
  Appliance& app = *m.app;
  bool reset = m.map.take_reset_request();
  if (m.map.take_relearn_request()) app.request_relearn();
  if (snap.uptime_s != m.last_uptime_s) {  // once a second: the daily reset
    m.last_uptime_s = snap.uptime_s;
    const std::int32_t sod = app.clock().local_seconds_of_day();
    if (m.map.midnight_reset() && crossed(m.last_sod, sod, static_cast<std::int32_t>(m.map.reset_minute()) * 60)) {
      reset = true;
      app.log().add(app.clock().now_us(), 'I', "daily counter reset at %02u:%02u", m.map.reset_minute() / 60u,
                    m.map.reset_minute() % 60u);
    }
    m.last_sod = sod;
  }
  if (reset) {
    app.totals().reset();
    ++m.state.resets;
    m.force_save.store(true);
    app.log().add(app.clock().now_us(), 'I', "counters reset");
  }
  for (int i = 0; i < out.n_events; ++i) m.outputs->pulse(out.events[i].line, out.events[i].direction);
  for (int i = 0; i < hc::cap::kMaxLines; ++i) m.state.lines[i] = app.totals().line(i);
  m.persist_state.store(m.state);

  FaultCounters& f = app.faults();
  f.modbus_refused = m.modbus->stats().refused.load();
  f.modbus_bad_frames = m.modbus->stats().bad_frames.load();
  f.modbus_slow_readers = m.modbus->stats().slow_readers.load();
  f.modbus_accept_failures = m.modbus->stats().accept_failures.load();
  f.modbus_idle_closed = m.modbus->stats().idle_closed.load();
  f.gpio_queue_overflows = m.health.pulses_lost.load();
  f.storage_errors = m.storage_errors.load();
  f.console_errors = m.console ? m.console->errors() : 0;
  m.health.modbus_served.store(m.modbus->stats().served.load());
  m.health.modbus_clients.store(static_cast<std::uint32_t>(m.modbus->stats().clients.load()));
  app.set_status_bit(kStatusStorageFault, m.storage_fault.load());
  if (f.gpio_queue_overflows != 0) app.set_status_bit(kStatusDegraded, true);  // others may set it too: never cleared here
}

void BuildingIo::shutdown() {
  if (!impl_) return;
  Impl& m = *impl_;
  m.stop.store(true);
  if (m.console_thread.joinable()) m.console_thread.join();
  if (m.modbus) m.modbus->stop();
  if (m.gpio_thread.joinable()) m.gpio_thread.join();
  if (m.persist_thread.joinable()) m.persist_thread.join();
  // Final save of the latest totals (the vision thread has stopped stepping).
  if (m.store && m.health.storage_ok.load()) {
    PersistState s = m.state;
    s.n_lines = static_cast<std::uint16_t>(m.app->pipeline_config().n_lines);
    for (int i = 0; i < hc::cap::kMaxLines; ++i) s.lines[i] = m.app->totals().line(i);
    m.save_now(s);
  }
  if (m.gpio) m.gpio->close();
  if (m.console_port) m.console_port->close();
  delete impl_;
  impl_ = nullptr;
}

}  // namespace hc::app
