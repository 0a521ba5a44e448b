// tests/alloc/modbus_alloc_test.cpp — the Modbus TCP server's per-request path (poll, recv, register map, send) and the appliance's vision thread with the building interfaces on (Modbus TCP serving a client) allocate nothing.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "../support/free_port.hpp"
#include "../support/temp_dir.hpp"
#include "../unit/io/running_source.hpp"
#include "alloc_counter.hpp"
#include "appliance.hpp"
#include "cli.hpp"
#include "io/modbus_server.hpp"
#include "io/register_map.hpp"

namespace {

using hc::test::arm_allocation_counter;
using hc::test::disarm_allocation_counter;

// The TCP server thread itself (ModbusServer on loopback, its poll / recv / RegisterMap::process /
// send path) while one client asks: whole requests, a request split across two writes, an
// exception. Counted on every thread: only the server thread and this one run, and this one
// allocates nothing in the loop.
TEST(SteadyState, ModbusTcpServerAllocatesNothingPerRequest) {
  hc::app::io::RegisterMap map;
  hc::app::io::RegisterMapConfig rc;
  rc.unlock_code = 4321;
  map.configure(rc);
  hc::test::RunningSource src(true);
  hc::app::io::ModbusServer server(map, src);
  int port = -1;
  std::string err;
  for (int attempt = 0; attempt < 10 && port < 0; ++attempt) {  // a new port if another process took it
    hc::app::io::TcpServerConfig cfg;
    cfg.bind = "127.0.0.1";
    cfg.port = hc::test::free_loopback_port();
    ASSERT_GT(cfg.port, 0) << "no free TCP port on 127.0.0.1";
    if (server.start_tcp(cfg, err)) port = cfg.port;
  }
  ASSERT_GT(port, 0) << err;
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const int one_ = 1;  // the second part of a split request goes at once, not after an ACK
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one_, sizeof one_);
  const std::uint8_t reqs[3][12] = {
      {0, 1, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 11},     // header registers
      {0, 2, 0, 0, 0, 6, 1, 0x04, 0, 100, 0, 32},   // line totals
      {0, 3, 0, 0, 0, 6, 1, 0x04, 0x01, 0xF0, 0, 9}, // past the map: exception
  };
  const int reply_len[3] = {7 + 2 + 22, 7 + 2 + 64, 7 + 2};
  std::uint8_t got[512];
  int served = 0;
  auto one = [&](int k) {
    const std::uint8_t* req = reqs[k % 3];
    if (k % 7 == 0) {  // in two writes: the server keeps the first part in the client's slot
      ASSERT_EQ(send(fd, req, 5, MSG_NOSIGNAL), 5);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      ASSERT_EQ(send(fd, req + 5, 7, MSG_NOSIGNAL), 7);
    } else {
      ASSERT_EQ(send(fd, req, 12, MSG_NOSIGNAL), 12);
    }
    int n = 0;
    while (n < reply_len[k % 3]) {
      pollfd p{fd, POLLIN, 0};
      ASSERT_GT(poll(&p, 1, 2000), 0) << "no reply";
      const ssize_t r = recv(fd, got + n, sizeof got - static_cast<std::size_t>(n), 0);
      ASSERT_GT(r, 0) << "dropped";
      n += static_cast<int>(r);
    }
    ASSERT_EQ(n, reply_len[k % 3]);
    ASSERT_EQ(got[1], req[1]);  // transaction id echoed
    ++served;
  };
  for (int i = 0; i < 10; ++i) one(i);  // warm-up
  const std::size_t before = hc::test::allocations_on_all_threads();
  for (int i = 0; i < 3000; ++i) one(i);
  const std::size_t n = hc::test::allocations_on_all_threads() - before;
  EXPECT_EQ(served, 3010);
  EXPECT_EQ(n, 0u) << "allocations in 3,000 Modbus TCP requests (server thread and client)";
  close(fd);
  server.stop();
}

// A Modbus TCP client on its own thread, from construction to stop(): connects to
// 127.0.0.1:port and reads the 11 header registers (function 0x04) over and over, about once a
// millisecond, so the appliance's Modbus server thread is serving while the vision thread runs.
// Keeps the number of good replies and the frame counter (input registers 5-6) of the last one;
// on any failure (connect, send, no reply in 2 s, a wrong or short reply) it records the error and
// stops asking.
class HeaderPoller {
 public:
  explicit HeaderPoller(int port) : thread_([this, port] { run(port); }) {}
  ~HeaderPoller() { stop(); }
  HeaderPoller(const HeaderPoller&) = delete;
  HeaderPoller& operator=(const HeaderPoller&) = delete;

  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  int replies() const { return replies_.load(); }
  std::uint32_t last_frames() const { return last_frames_.load(); }
  const char* error() const { return error_.load(); }  // nullptr while all is well

 private:
  void run(int port) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      error_.store("cannot connect");
      if (fd >= 0) close(fd);
      return;
    }
    constexpr int kReplyLen = 7 + 2 + 22;  // MBAP, function + byte count, 11 registers
    std::uint8_t req[12] = {0, 0, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 11};
    std::uint8_t got[64];
    for (std::uint16_t tid = 1; !stop_.load(); ++tid) {
      req[0] = static_cast<std::uint8_t>(tid >> 8);
      req[1] = static_cast<std::uint8_t>(tid);
      if (send(fd, req, sizeof req, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof req)) {
        error_.store("send failed");
        break;
      }
      int n = 0;
      while (n < kReplyLen) {
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, 2000) <= 0) break;
        const ssize_t r = recv(fd, got + n, sizeof got - static_cast<std::size_t>(n), 0);
        if (r <= 0) break;
        n += static_cast<int>(r);
      }
      if (n != kReplyLen || got[0] != req[0] || got[1] != req[1] || got[7] != 0x04 || got[8] != 22) {
        error_.store(n < kReplyLen ? "no whole reply within 2 s" : "wrong reply");
        break;
      }
      const int f = 9 + 2 * hc::app::io::ir::kFrames;  // u32, high word first (the board's word order)
      last_frames_.store(static_cast<std::uint32_t>(got[f]) << 24 | static_cast<std::uint32_t>(got[f + 1]) << 16 |
                         static_cast<std::uint32_t>(got[f + 2]) << 8 | got[f + 3]);
      replies_.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    close(fd);
  }

  std::atomic<bool> stop_{false};
  std::atomic<int> replies_{0};
  std::atomic<std::uint32_t> last_frames_{0};
  std::atomic<const char*> error_{nullptr};
  std::thread thread_;  // last: started once the members it uses exist
};

// The appliance loop with every building interface on (Modbus TCP on a free loopback port of its
// own, GPIO relay + LED, storage at a short interval) while a client polls the Modbus server: the
// vision thread (this one, which runs step() and so after_frame()) allocates nothing. The counter
// is armed for this thread only; the Modbus server, client, GPIO and storage threads are not
// counted here (ModbusTcpServerAllocatesNothingPerRequest covers the server's request path).
TEST(SteadyState, BuildingIoAfterFrameAllocatesNothing) {
  hc::test::TempDir tmp("hc-alloc-io-");  // storage.dir; first, so it outlives the appliance
  const std::string dir = tmp.path();
  std::unique_ptr<hc::app::Appliance> app;
  int port = -1;
  constexpr int kAttempts = 3;
  for (int attempt = 1; attempt <= kAttempts && !app; ++attempt) {
    port = hc::test::free_loopback_port();
    ASSERT_GT(port, 0) << "no free TCP port on 127.0.0.1";
    hc::app::Config cfg;
    std::string err;
    const std::vector<std::string> sets = {"camera.fps=240", "status.enabled=false", "console.device=none",
                                           "modbus.tcp.port=" + std::to_string(port), "gpio.driver=fake",
                                           "gpio.fault_relay_offset=3", "gpio.heartbeat_offset=4",
                                           std::string("storage.dir=") + dir, "storage.interval_s=0.1",
                                           "counters.midnight_reset=true"};
    ASSERT_TRUE(hc::app::load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", sets, cfg, err)) << err;
    auto a = std::make_unique<hc::app::Appliance>();
    ASSERT_TRUE(a->init(cfg, err)) << err;
    // A failed listen is only a configuration error (the only one this configuration can raise):
    // most likely another process took the port since the probe, so another one.
    if ((a->status_bits() & hc::app::kStatusConfigError) == 0) {
      app = std::move(a);
    } else {
      a->shutdown();
    }
  }
  ASSERT_TRUE(app) << "configuration error on the host-sim board in " << kAttempts
                   << " attempts (Modbus TCP not listening on 127.0.0.1:" << port << "? see stderr)";
  HeaderPoller client(port);
  for (int i = 0; i < 30; ++i) ASSERT_NE(app->step(), hc::app::StepResult::end_of_stream);
  for (int i = 0; i < 2000 && client.replies() == 0 && !client.error(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // connected and served once
  ASSERT_GT(client.replies(), 0) << (client.error() ? client.error() : "no reply in 2 s");
  const std::uint32_t frames_before = client.last_frames();
  arm_allocation_counter();
  const int replies_before = client.replies();
  int frames = 0;
  for (int i = 0; i < 120; ++i) frames += app->step() == hc::app::StepResult::frame;
  const int replies_during = client.replies() - replies_before;
  const std::size_t n = disarm_allocation_counter();
  client.stop();
  EXPECT_EQ(frames, 120);
  EXPECT_EQ(n, 0u) << "allocations on the vision thread in 120 frames with the building interfaces on";
  EXPECT_EQ(client.error(), nullptr) << client.error();
  EXPECT_GT(replies_during, 0) << "the Modbus server answered nothing during the measured frames";
  EXPECT_GT(client.last_frames(), frames_before) << "the frame counter on Modbus did not move";
  app->shutdown();
  EXPECT_TRUE(tmp.remove());
}

}  // namespace
