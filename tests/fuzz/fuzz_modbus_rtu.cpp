// tests/fuzz/fuzz_modbus_rtu.cpp — arbitrary bytes on the Modbus RTU line (a pty into ModbusServer's own RTU framing): it always recovers.
// The server (unit 1, 115200 baud, unlock code 4321) runs on its thread for the whole run; each
// input is written to the master side in one burst. Invariants: after the line has been silent,
// a valid request (read input register 0) is answered with the map version within 2 s, whatever
// the input was (the exact reply frame, CRC included). Slow by nature: line silences are real
// time, so a few dozen inputs per second.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "io/modbus_server.hpp"
#include "io/register_map.hpp"
#include "../unit/io/running_source.hpp"

namespace {

using namespace hc::app::io;

struct Line {
  int master = -1;
  int slave = -1;  // kept open so the pty never hangs up between inputs
  RegisterMap map;
  hc::test::RunningSource src{true};
  ModbusServer* server = nullptr;
};

Line& line() {
  static Line* l = [] {
    auto* n = new Line;
    char name[128] = {};
    if (::openpty(&n->master, &n->slave, name, nullptr, nullptr) != 0) {
      std::perror("fuzz_modbus_rtu: openpty");
      std::abort();
    }
    termios t{};
    ::tcgetattr(n->slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(n->slave, TCSANOW, &t);
    ::fcntl(n->master, F_SETFL, ::fcntl(n->master, F_GETFL) | O_NONBLOCK);
    RegisterMapConfig rc;
    rc.unlock_code = 4321;
    n->map.configure(rc);
    n->server = new ModbusServer(n->map, n->src);
    RtuServerConfig cfg;
    cfg.device = name;
    cfg.baud = 115200;
    cfg.parity = 'N';
    cfg.unit_id = 1;
    std::string err;
    if (!n->server->start_rtu(cfg, err)) {
      std::fprintf(stderr, "fuzz_modbus_rtu: %s\n", err.c_str());
      std::abort();
    }
    return n;
  }();
  return *l;
}

// Reads what the server sends until the line has been quiet for quiet_ms (or deadline_ms passed).
std::string drain(int fd, int quiet_ms, int deadline_ms) {
  std::string got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(deadline_ms);
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, quiet_ms) <= 0) break;
    char buf[512];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) got.append(buf, static_cast<std::size_t>(n));
  }
  return got;
}

void write_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      pollfd po{fd, POLLOUT, 0};
      ::poll(&po, 1, 100);
      continue;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1024) return 0;  // more than the pty holds in one burst
  Line& l = line();
  write_all(l.master, data, size);
  (void)drain(l.master, 10, 1000);  // the answers to the input (not checked), then silence

  std::uint8_t probe[8] = {1, 0x04, 0, 0, 0, 1, 0, 0};
  const std::uint16_t crc = crc16_modbus(probe, 6);
  probe[6] = static_cast<std::uint8_t>(crc & 0xFF);
  probe[7] = static_cast<std::uint8_t>(crc >> 8);
  std::uint8_t want[7] = {1, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion), 0, 0};
  const std::uint16_t wcrc = crc16_modbus(want, 5);
  want[5] = static_cast<std::uint8_t>(wcrc & 0xFF);
  want[6] = static_cast<std::uint8_t>(wcrc >> 8);
  const std::string answer(reinterpret_cast<const char*>(want), sizeof want);

  std::string got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  write_all(l.master, probe, sizeof probe);
  while (std::chrono::steady_clock::now() < end && got.size() < 4096) {
    pollfd p{l.master, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) {  // quiet: a late answer to the input may have torn the probe; ask again
      write_all(l.master, probe, sizeof probe);
      continue;
    }
    char buf[512];
    const ssize_t n = ::read(l.master, buf, sizeof buf);
    if (n > 0) got.append(buf, static_cast<std::size_t>(n));
    if (got.find(answer) != std::string::npos) return 0;
  }
  std::fprintf(stderr, "fuzz_modbus_rtu: a valid request was not answered within 2 s after this input (%zu bytes back)\n",
               got.size());
  std::abort();
}
