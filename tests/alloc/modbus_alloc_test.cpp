// tests/alloc/modbus_alloc_test.cpp — the Modbus TCP server's per-request path (poll, recv, register map, send) and the appliance loop with the building interfaces on allocate nothing.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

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

// The appliance loop with every building interface on (Modbus TCP, GPIO relay + LED, storage
// at a short interval): the vision thread, after_frame() included, allocates nothing.
TEST(SteadyState, BuildingIoAfterFrameAllocatesNothing) {
  hc::test::TempDir tmp("hc-alloc-io-");  // storage.dir; first, so it outlives the appliance
  const std::string dir = tmp.path();
  hc::app::Config cfg;
  std::string err;
  const std::vector<std::string> sets = {"camera.fps=240", "status.enabled=false", "console.device=none",
                                         "modbus.tcp.port=0", "gpio.driver=fake", "gpio.fault_relay_offset=3",
                                         "gpio.heartbeat_offset=4", std::string("storage.dir=") + dir,
                                         "storage.interval_s=0.1", "counters.midnight_reset=true"};
  ASSERT_TRUE(hc::app::load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", sets, cfg, err)) << err;
  auto app = std::make_unique<hc::app::Appliance>();
  ASSERT_TRUE(app->init(cfg, err)) << err;
  for (int i = 0; i < 30; ++i) ASSERT_NE(app->step(), hc::app::StepResult::end_of_stream);
  arm_allocation_counter();
  int frames = 0;
  for (int i = 0; i < 120; ++i) frames += app->step() == hc::app::StepResult::frame;
  const std::size_t n = disarm_allocation_counter();
  EXPECT_EQ(frames, 120);
  EXPECT_EQ(n, 0u) << "allocations on the vision thread in 120 frames with the building interfaces on";
  app->shutdown();
  EXPECT_TRUE(tmp.remove());
}

}  // namespace
