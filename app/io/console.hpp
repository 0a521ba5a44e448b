// app/io/console.hpp — the serial diagnostics console: line editing, a bounded line buffer, the command set.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "hal/serial.hpp"
#include "hal/storage.hpp"

namespace hc::app {
class Appliance;
}

namespace hc::app::io {

// What `selftest` and `status` report about the building interfaces (filled by BuildingIo).
struct IoHealth {
  std::atomic<bool> modbus_tcp{false};   // TCP server listening
  std::atomic<bool> modbus_rtu{false};   // RTU port open
  std::atomic<bool> gpio_ok{false};      // bank opened
  std::atomic<bool> storage_ok{false};   // storage opened
  std::atomic<std::int8_t> last_save{-1};  // hal::Status of the last counter save; -1 = none yet
  std::atomic<std::uint32_t> saves{0};
  std::atomic<std::uint32_t> modbus_served{0};
  std::atomic<std::uint32_t> modbus_clients{0};
  std::atomic<std::uint32_t> pulses_lost{0};
  std::atomic<std::uint32_t> gpio_errors{0};
};

struct ConsoleConfig {
  std::string pin;          // empty: configuration changes refused
  bool echo = false;        // echo typed characters (a terminal on a tty); off on stdio
  std::string save_path;    // shown by `config save` (the storage record "site.conf")
};

// Feed bytes with feed() (or let poll() read them from the port); complete lines are executed.
// Line editing: backspace/DEL erase, Ctrl-U erases the line, Ctrl-C abandons it, ANSI escape
// sequences (arrow keys) are ignored (a control byte ends an unfinished one), CR, LF or CR LF end
// a line. A line longer than kLineBytes - 1 is discarded whole with an error when it ends; a line
// with other control or non-ASCII bytes is rejected with an error. Nothing is ever executed from
// a partial line.
// Thread safety: one thread (the console thread). Commands may allocate (not the vision thread).
class Console {
 public:
  static constexpr std::size_t kLineBytes = 160;
  static constexpr std::uint64_t kPinIdleUs = 10u * 60u * 1000000u;  // a PIN stays accepted 10 min idle

  Console(Appliance& app, hal::SerialPort& port, hal::Storage* storage, const IoHealth& health, ConsoleConfig cfg);
  void banner();
  void feed(const std::uint8_t* p, std::size_t n);
  // Reads once (up to timeout_ms) and processes what arrived. False once the port reports end
  // of stream or an error: the caller stops (stdio) or reopens (a tty).
  bool poll(std::uint32_t timeout_ms);
  std::uint32_t errors() const { return errors_; }
  std::uint32_t commands() const { return commands_; }

 private:
  void end_line();
  void execute(const char* line);
  void out(const char* s);
  void outf(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  void prompt();
  bool pin_ok();
  void cmd_help();
  void cmd_status();
  void cmd_counts();
  void cmd_tracks();
  void cmd_log();
  void cmd_selftest();
  void cmd_config(const char* args);
  void config_set(const std::string& key, const std::string& value);
  void config_save();

  Appliance& app_;
  hal::SerialPort& port_;
  hal::Storage* storage_;
  const IoHealth& health_;
  ConsoleConfig cfg_;
  std::unique_ptr<Config> pending_;  // the running configuration plus the console's changes
  std::vector<std::pair<std::string, std::string>> changes_;

  char line_[kLineBytes] = {};
  std::size_t len_ = 0;
  bool overflow_ = false;
  bool garbage_ = false;
  int escape_ = 0;       // 0 none, 1 after ESC, 2 inside CSI
  bool last_cr_ = false;
  bool awaiting_pin_ = false;
  std::string pending_command_;
  std::uint64_t pin_until_us_ = 0;
  std::uint32_t errors_ = 0;
  std::uint32_t commands_ = 0;
};

}  // namespace hc::app::io
