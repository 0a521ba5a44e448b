// tests/fuzz/fuzz_console.cpp — arbitrary serial bytes into the console (FakeSerial, polled as the console thread does): no crash, no wedge.
// Input: byte 0 picks the unit's options (bit 0: a service PIN "2468" or none, bit 1: echo,
// bit 2: no storage); the rest arrives on the serial line. Invariants: every byte written back
// is printable ASCII or CR, LF, BS, ESC (the console never reflects control or non-ASCII bytes),
// and whatever state the input left, Ctrl-C then "version" is answered.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "appliance.hpp"
#include "cli.hpp"
#include "fake/fake_backends.hpp"
#include "io/console.hpp"
#include "../unit/io/tiny_appliance.hpp"

namespace {

struct World {
  hc::drivers::FakeClock clock;
  std::unique_ptr<hc::app::Appliance> app;
  hc::app::io::IoHealth health;
};

// One appliance for the whole run (as tests/unit/io/console_test.cpp's Rig builds it): a fresh
// console per input, so nothing but the appliance's log carries over between inputs.
World& world() {
  static World* w = [] {
    auto* n = new World;
    std::string err;
    n->app = hc::test::make_tiny_appliance(n->clock, err);
    if (!n->app) {
      std::fprintf(stderr, "fuzz_console: appliance: %s\n", err.c_str());
      std::abort();
    }
    return n;
  }();
  return *w;
}

void check_output(const std::string& out) {
  for (unsigned char c : out) {
    if ((c >= 0x20 && c <= 0x7E) || c == '\n' || c == '\r' || c == '\b' || c == 0x1B) continue;
    std::fprintf(stderr, "fuzz_console: the console wrote byte 0x%02x\n", c);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  World& w = world();
  const std::uint8_t opt = data[0];
  hc::drivers::FakeSerial port;
  hc::drivers::FakeStorage storage;
  hc::app::io::ConsoleConfig cc;
  cc.pin = (opt & 1) ? "2468" : "";
  cc.echo = (opt & 2) != 0;
  cc.save_path = "/tmp/fuzz/site.conf";
  hc::app::io::Console console(*w.app, port, (opt & 4) ? nullptr : &storage, w.health, cc);
  console.banner();

  // The console thread's loop: poll() reads at most 256 bytes at a time.
  port.feed(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  for (std::size_t polls = (size - 1) / 256 + 2; polls > 0; --polls) {
    if (!console.poll(0)) {
      std::fprintf(stderr, "fuzz_console: poll() reported the port closed\n");
      std::abort();
    }
  }
  check_output(port.output);

  // Never wedged: mid escape sequence, mid line, at a PIN prompt, Ctrl-C then a line is served.
  port.output.clear();
  static const char kRecover[] = "\x03version\n";
  console.feed(reinterpret_cast<const std::uint8_t*>(kRecover), sizeof kRecover - 1);
  if (port.output.find("Modbus map 1") == std::string::npos) {
    std::fprintf(stderr, "fuzz_console: Ctrl-C + 'version' not answered; output:\n%s\n", port.output.c_str());
    std::abort();
  }
  check_output(port.output);
  return 0;
}
