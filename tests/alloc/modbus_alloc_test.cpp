// tests/alloc/modbus_alloc_test.cpp — libmodbus receive + register map + reply, the Modbus server's per-request path, allocates nothing.
#include <gtest/gtest.h>
#include <modbus/modbus.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>

#include <memory>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "appliance.hpp"
#include "cli.hpp"
#include "io/register_map.hpp"

namespace {

using hc::test::arm_allocation_counter;
using hc::test::disarm_allocation_counter;

// The same calls the TCP server thread makes per request (modbus_set_socket, modbus_receive,
// RegisterMap::process, send), over a socketpair standing in for the client connection.
TEST(SteadyState, ModbusRequestPathAllocatesNothing) {
  int sv[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", 1502);  // context only; never connects
  ASSERT_NE(ctx, nullptr);
  hc::app::io::RegisterMap map;
  hc::app::io::RegisterMapConfig rc;
  rc.unlock_code = 4321;
  map.configure(rc);
  hc::app::Snapshot snap;
  snap.status_bits = hc::app::kStatusRunning;
  snap.n_lines = 2;
  snap.lines[0] = {12, 34};
  const std::uint8_t reqs[3][12] = {
      {0, 1, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 11},     // header registers
      {0, 2, 0, 0, 0, 6, 1, 0x04, 0, 100, 0, 32},   // line totals
      {0, 3, 0, 0, 0, 6, 1, 0x04, 0x01, 0xF0, 0, 9}, // past the map: exception
  };
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  std::uint8_t reply[7 + hc::app::io::kMaxPduBytes];
  std::uint8_t sink[512];
  int served = 0;
  auto one = [&](int k) {
    ASSERT_EQ(write(sv[1], reqs[k % 3], 12), 12);
    modbus_set_socket(ctx, sv[0]);
    const int n = modbus_receive(ctx, query);
    ASSERT_EQ(n, 12);
    const int rlen = map.process(query + 7, n - 7, snap, 1000, reply + 7);
    std::memcpy(reply, query, 7);
    reply[5] = static_cast<std::uint8_t>(rlen + 1);
    ASSERT_EQ(send(sv[0], reply, static_cast<std::size_t>(7 + rlen), MSG_NOSIGNAL), 7 + rlen);
    ASSERT_GT(read(sv[1], sink, sizeof sink), 0);
    ++served;
  };
  for (int i = 0; i < 10; ++i) one(i);  // warm-up
  arm_allocation_counter();
  for (int i = 0; i < 3000; ++i) one(i);
  const std::size_t n = disarm_allocation_counter();
  EXPECT_EQ(served, 3010);
  EXPECT_EQ(n, 0u) << "allocations in 3,000 Modbus requests";
  modbus_set_socket(ctx, -1);
  modbus_free(ctx);
  close(sv[0]);
  close(sv[1]);
}

// The appliance loop with every building interface on (Modbus TCP, GPIO relay + LED, storage
// at a short interval): the vision thread, after_frame() included, allocates nothing.
TEST(SteadyState, BuildingIoAfterFrameAllocatesNothing) {
  char dir[] = "/tmp/hc-alloc-io-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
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
  std::string rm = std::string("rm -rf ") + dir;
  EXPECT_EQ(std::system(rm.c_str()), 0);
}

}  // namespace
