// tests/unit/io/console_test.cpp — console commands on FakeSerial: every command, PIN, garbage, overlong lines, editing.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "appliance.hpp"
#include "cli.hpp"
#include "fake/fake_backends.hpp"
#include "io/console.hpp"
#include "tiny_appliance.hpp"

namespace {

using hc::drivers::FakeClock;
using hc::drivers::FakeSerial;
using hc::drivers::FakeStorage;

struct Rig {
  FakeClock clock;
  std::unique_ptr<hc::app::Appliance> app;
  FakeSerial port;
  FakeStorage storage;
  hc::app::io::IoHealth health;
  std::unique_ptr<hc::app::io::Console> console;

  explicit Rig(const std::string& pin = "2468") {
    std::string err;
    app = hc::test::make_tiny_appliance(clock, err);
    if (!app) {  // no rig, no test: say why and stop
      std::fprintf(stderr, "console_test: appliance: %s\n", err.c_str());
      std::abort();
    }
    hc::app::io::ConsoleConfig cc;
    cc.pin = pin;
    cc.save_path = "/tmp/x/site.conf";
    console = std::make_unique<hc::app::io::Console>(*app, port, &storage, health, cc);
  }
  std::string run(const std::string& input) {
    port.output.clear();
    console->feed(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    return port.output;
  }
};

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(IoConsole, EveryCommandAnswers) {
  Rig r;
  EXPECT_TRUE(has(r.run("help\n"), "config set KEY VALUE"));
  EXPECT_TRUE(has(r.run("status\n"), "status bits 0x"));
  EXPECT_TRUE(has(r.run("status\n"), "frames=3"));
  const std::string counts = r.run("counts\n");
  EXPECT_TRUE(has(counts, "no count lines configured") || has(counts, " in=")) << counts;
  EXPECT_TRUE(has(r.run("tracks\n"), "track(s) reported"));
  EXPECT_TRUE(has(r.run("config show\n"), "board.name = host-sim"));
  EXPECT_TRUE(has(r.run("log\n"), "started: camera fake"));
  EXPECT_TRUE(has(r.run("version\n"), "Modbus map 1"));
  EXPECT_TRUE(has(r.run("selftest\n"), "selftest:"));
  EXPECT_TRUE(has(r.run("bg relearn\n"), "ok: background relearn requested"));
  EXPECT_FALSE(r.app->restart_requested());
  EXPECT_TRUE(has(r.run("restart\n"), "restarting"));
  EXPECT_TRUE(r.app->restart_requested());
  EXPECT_EQ(r.console->errors(), 0u);
}

TEST(IoConsole, UnknownCommandsAndBadUsageGetErrors) {
  Rig r;
  EXPECT_TRUE(has(r.run("frobnicate now\n"), "error: unknown command 'frobnicate'"));
  EXPECT_TRUE(has(r.run("bg\n"), "error: usage: bg relearn"));
  EXPECT_TRUE(has(r.run("config\n"), "error: usage: config show"));
  EXPECT_TRUE(has(r.run("config set onlykey\n"), "error: usage: config set KEY VALUE"));
  EXPECT_EQ(r.console->errors(), 4u);
  EXPECT_EQ(r.run("\n\r\n"), "> > ");  // empty lines: just prompts; CR LF is one line end
}

TEST(IoConsole, ConfigSetNeedsThePin) {
  Rig r;
  std::string o = r.run("config set gpio.pulse_ms 150\n");
  EXPECT_TRUE(has(o, "service PIN required"));
  EXPECT_TRUE(has(o, "PIN: "));
  o = r.run("1111\n");
  EXPECT_TRUE(has(o, "error: wrong PIN; nothing changed"));
  EXPECT_TRUE(has(r.run("config save\n"), "service PIN required"));
  o = r.run("2468\n");
  EXPECT_TRUE(has(o, "PIN accepted"));
  EXPECT_TRUE(has(o, "nothing to save"));
  o = r.run("config set gpio.pulse_ms 150\n");  // PIN still accepted
  EXPECT_TRUE(has(o, "ok: gpio.pulse_ms = 150"));
  o = r.run("config set gpio.pulse_ms 0\n");
  EXPECT_TRUE(has(o, "error: ")) << o;
  EXPECT_TRUE(has(o, "nothing changed"));
  EXPECT_TRUE(has(r.run("config set no.such.key 1\n"), "unknown key 'no.such.key'"));
  EXPECT_TRUE(has(r.run("config show\n"), "(pending) gpio.pulse_ms = 150"));
  o = r.run("config save\n");
  EXPECT_TRUE(has(o, "saved 1 change(s) to /tmp/x/site.conf")) << o;
  ASSERT_TRUE(r.storage.records.count("site.conf"));
  const std::string text(r.storage.records["site.conf"].begin(), r.storage.records["site.conf"].end());
  EXPECT_TRUE(has(text, "gpio.pulse_ms = 150")) << text;
  // The saved file is a valid site file.
  hc::app::Config check;
  std::string err;
  EXPECT_TRUE(check.load_text(text, "site.conf", err)) << err;
  EXPECT_EQ(check.get_int("gpio.pulse_ms"), 150);
  // After the idle window the PIN is asked again.
  r.clock.advance_us(hc::app::io::Console::kPinIdleUs + 1);
  EXPECT_TRUE(has(r.run("config set gpio.gap_ms 120\n"), "service PIN required"));
}

TEST(IoConsole, EmptyPinRefusesChanges) {
  Rig r("");
  EXPECT_TRUE(has(r.run("config set gpio.pulse_ms 150\n"), "configuration changes are disabled"));
  EXPECT_TRUE(r.storage.records.empty());
}

TEST(IoConsole, OverlongLineIsRejectedWhole) {
  Rig r;
  std::string o = r.run(std::string(5000, 'x') + "\n");
  EXPECT_TRUE(has(o, "error: line too long")) << o.substr(0, 200);
  EXPECT_FALSE(has(o, "unknown command"));
  // An overlong line that starts like a command is not executed.
  o = r.run("restart" + std::string(400, ' ') + "x\n");
  EXPECT_TRUE(has(o, "error: line too long"));
  EXPECT_FALSE(r.app->restart_requested());
  // The next line works.
  EXPECT_TRUE(has(r.run("version\n"), "headcount"));
  // The longest line that fits is accepted.
  o = r.run("bg " + std::string(hc::app::io::Console::kLineBytes - 4, 'r') + "\n");
  EXPECT_TRUE(has(o, "usage: bg relearn")) << o;
}

TEST(IoConsole, BinaryNoiseNeverExecutesAndNeverWedges) {
  Rig r;
  std::string noise;
  std::uint32_t x = 12345;
  for (int i = 0; i < 200000; ++i) {
    x = x * 1103515245u + 12345u;
    noise.push_back(static_cast<char>(x >> 24));
  }
  const std::string o = r.run(noise);
  EXPECT_FALSE(r.app->restart_requested());
  EXPECT_GT(r.console->errors(), 0u);
  EXPECT_TRUE(has(o, "error: "));
  // Whatever state the noise left (mid escape sequence, partial line), Ctrl-C then a line recovers.
  EXPECT_TRUE(has(r.run("\x03version\n"), "Modbus map 1"));
  EXPECT_TRUE(has(r.run("sta\x01tus\n"), "error: unreadable input"));
}

TEST(IoConsole, ControlBytesEndAnEscapeSequence) {
  // Line noise that leaves the console inside an ESC [ sequence must not swallow the Ctrl-C, CR
  // or LF that follow (found by tests/fuzz/fuzz_console.cpp).
  Rig r;
  r.run("status\x1b[1;");
  EXPECT_TRUE(has(r.run("\x03version\n"), "Modbus map 1"));
  r.run("\x1b[");
  EXPECT_TRUE(has(r.run("\nversion\n"), "Modbus map 1"));
  r.run("ver\x1b");
  EXPECT_TRUE(has(r.run("\x03version\n"), "Modbus map 1"));
  EXPECT_TRUE(has(r.run("vers\x1b[Dion\n"), "Modbus map 1"));  // an arrow key is still ignored
}

TEST(IoConsole, LineEditing) {
  Rig r;
  EXPECT_TRUE(has(r.run("verx\x7fsion\n"), "Modbus map 1"));         // DEL
  EXPECT_TRUE(has(r.run("garbage\x15version\n"), "Modbus map 1"));   // Ctrl-U
  EXPECT_TRUE(has(r.run("vers\x1b[Dion\n"), "Modbus map 1"));        // arrow key ignored
  EXPECT_TRUE(has(r.run("  version  \r"), "Modbus map 1"));          // CR alone, spaces trimmed
  EXPECT_TRUE(has(r.run("\tversion\r\n"), "Modbus map 1"));          // tab as space
}

}  // namespace
