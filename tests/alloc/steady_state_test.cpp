// tests/alloc/steady_state_test.cpp — proves the appliance's steady-state loop allocates nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "../support/free_port.hpp"
#include "../support/temp_dir.hpp"
#include "alloc_counter.hpp"
#include "appliance.hpp"
#include "cli.hpp"

namespace {

using hc::test::arm_allocation_counter;
using hc::test::disarm_allocation_counter;
using hc::test::free_loopback_port;

// The guard must be able to fail: it sees a deliberate allocation of each kind.
TEST(AllocationGuard, CatchesDeliberateAllocations) {
  arm_allocation_counter();
  auto* p = new int(42);
  asm volatile("" : : "g"(p) : "memory");
  std::size_t after_new = disarm_allocation_counter();
  delete p;
  EXPECT_GE(after_new, 1u);

  arm_allocation_counter();
  void* m = std::malloc(64);
  asm volatile("" : : "g"(m) : "memory");  // keep the compiler from eliding the pair
  std::size_t after_malloc = disarm_allocation_counter();
  std::free(m);
  EXPECT_GE(after_malloc, 1u);

  arm_allocation_counter();
  std::vector<int> v;
  v.push_back(1);  // a container growing is an allocation too
  std::size_t after_vector = disarm_allocation_counter();
  EXPECT_GE(after_vector, 1u);

  arm_allocation_counter();
  std::string s(100, 'x');  // beyond the small-string buffer
  std::size_t after_string = disarm_allocation_counter();
  EXPECT_GE(after_string, 1u);
}

TEST(AllocationGuard, QuietCodeCountsZero) {
  arm_allocation_counter();
  volatile int x = 0;
  for (int i = 0; i < 1000; ++i) x = x + i;
  EXPECT_EQ(disarm_allocation_counter(), 0u);
}

// The appliance on the host-sim board, with its Modbus TCP server on a port of this test's own:
// the board's fixed 1502 would clash with any other test process running at the same time
// (ctest -j, two CI jobs), and a failed listen is only a configuration error, so the test would
// pass without the server it means to exercise. Fails the test unless the server is listening
// (no configuration error: the only one the host-sim board can raise here is a failed listen);
// retries on a new port, since another process may take the probed one before the listen.
std::unique_ptr<hc::app::Appliance> start(const std::vector<std::string>& extra) {
  constexpr int kAttempts = 3;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    const int port = free_loopback_port();
    EXPECT_GT(port, 0) << "no free TCP port on 127.0.0.1";
    if (port <= 0) return nullptr;
    hc::app::Config cfg;
    std::string err;
    std::vector<std::string> sets = {"camera.fps=0", "status.enabled=false", "modbus.tcp.port=" + std::to_string(port)};
    sets.insert(sets.end(), extra.begin(), extra.end());
    bool ok = hc::app::load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", sets, cfg, err);
    EXPECT_TRUE(ok) << err;
    if (!ok) return nullptr;
    auto app = std::make_unique<hc::app::Appliance>();
    ok = app->init(cfg, err);
    EXPECT_TRUE(ok) << err;
    if (!ok) return nullptr;
    if ((app->status_bits() & hc::app::kStatusConfigError) == 0) return app;
    app->shutdown();  // most likely the port was taken since the probe: another one
    if (attempt == kAttempts) {
      ADD_FAILURE() << "configuration error on the host-sim board in " << kAttempts
                    << " attempts (Modbus TCP not listening on 127.0.0.1:" << port << "? see stderr)";
    }
  }
  return nullptr;
}

// The board's own camera (host-sim) and the whole pipeline: 1,000 frames after warm-up, zero
// allocations on the vision thread.
TEST(SteadyState, ApplianceLoopAllocatesNothing) {
  const hc::test::TempDir store("hc_alloc_state_");  // not the board's storage.dir, shared by every run
  auto app = start({"storage.dir=" + store.path()});
  ASSERT_TRUE(app);
  for (int i = 0; i < 50; ++i) ASSERT_NE(app->step(), hc::app::StepResult::end_of_stream);
  arm_allocation_counter();
  int frames = 0;
  for (int i = 0; i < 1000; ++i) frames += app->step() == hc::app::StepResult::frame;
  std::size_t n = disarm_allocation_counter();
  EXPECT_EQ(frames, 1000);
  EXPECT_EQ(n, 0u) << "allocations in 1,000 steady-state frames";
  app->shutdown();
}

// The same at 320x240, where frames are cheap enough to compare peak RSS after 1,000 and 10,000.
TEST(SteadyState, PeakRssFlatFrom1000To10000Frames) {
  const hc::test::TempDir store("hc_alloc_state_");  // not the board's storage.dir, shared by every run
  auto app = start({"camera.width=320", "camera.height=240", "camera.focal_px=256.75", "camera.cx=159.5",
                    "camera.cy=119.5", "run.max_disparity=32", "storage.dir=" + store.path()});
  ASSERT_TRUE(app);
  for (int i = 0; i < 1000; ++i) app->step();
  const std::uint64_t rss_1000 = hc::app::peak_rss_kb();
  arm_allocation_counter();
  for (int i = 0; i < 9000; ++i) app->step();
  std::size_t n = disarm_allocation_counter();
  const std::uint64_t rss_10000 = hc::app::peak_rss_kb();
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(rss_1000, rss_10000) << "peak RSS grew between frame 1,000 and 10,000";
  EXPECT_EQ(app->snapshot().frames, 10000u);
  app->shutdown();
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
