// tests/unit/io/modbus_rtu_test.cpp — the Modbus RTU server's own framing on a pty: answers, and recovers from a noise burst.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "io/modbus_server.hpp"
#include "io/register_map.hpp"

namespace {

using namespace hc::app::io;

class Running final : public SnapshotSource {
 public:
  hc::app::Snapshot snapshot() const override {
    hc::app::Snapshot s;
    s.status_bits = hc::app::kStatusRunning;
    return s;
  }
  std::uint64_t now_us() const override { return 1000; }
};

std::vector<std::uint8_t> framed(std::vector<std::uint8_t> f) {
  const std::uint16_t crc = crc16_modbus(f.data(), static_cast<int>(f.size()));
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

// Reads from fd until `want` has arrived or timeout_ms passed; returns what arrived.
std::string read_until(int fd, const std::string& want, int timeout_ms) {
  std::string got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (got.find(want) == std::string::npos && std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    char buf[512];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) got.append(buf, static_cast<std::size_t>(n));
  }
  return got;
}

TEST(IoModbusRtu, NoiseBurstLongerThanAFrameBufferDoesNotWedgeTheServer) {
  int master = -1, slave = -1;
  char name[128] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) GTEST_SKIP() << "no pseudo-terminal available";
  termios t{};
  ::tcgetattr(slave, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(slave, TCSANOW, &t);
  RegisterMap map;
  map.configure({});
  Running src;
  ModbusServer server(map, src);
  RtuServerConfig cfg;
  cfg.device = name;
  cfg.baud = 115200;
  cfg.parity = 'N';
  cfg.unit_id = 1;
  std::string err;
  ASSERT_TRUE(server.start_rtu(cfg, err)) << err;

  const std::vector<std::uint8_t> request = framed({1, 0x04, 0, 0, 0, 1});  // input register 0
  const std::vector<std::uint8_t> answer = framed({1, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion)});
  const std::string want(answer.begin(), answer.end());
  ASSERT_EQ(::write(master, request.data(), request.size()), static_cast<ssize_t>(request.size()));
  EXPECT_NE(read_until(master, want, 2000).find(want), std::string::npos) << "no answer before the noise";

  // 300 bytes without a line silence: more than one RTU frame buffer (256 bytes). The server
  // used to stop reading once its buffer was full and spin on zero-byte reads for ever (found by
  // tests/fuzz/fuzz_modbus_rtu.cpp).
  std::vector<std::uint8_t> noise(300, 0);
  noise[0] = 1;
  noise[1] = 0x41;  // a function code the server does not know: no length to frame it by
  ASSERT_EQ(::write(master, noise.data(), noise.size()), static_cast<ssize_t>(noise.size()));
  (void)read_until(master, "\x01\xc1", 200);  // whatever it answers to the noise, then line silence

  ASSERT_EQ(::write(master, request.data(), request.size()), static_cast<ssize_t>(request.size()));
  EXPECT_NE(read_until(master, want, 2000).find(want), std::string::npos) << "no answer after the noise burst";
  server.stop();
  ::close(master);
  ::close(slave);
}

}  // namespace
