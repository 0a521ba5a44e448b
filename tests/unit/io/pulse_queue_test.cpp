// tests/unit/io/pulse_queue_test.cpp — pulse width/gap timing, bursts, overflow, relay and heartbeat on FakeGpio + FakeClock.
#include <gtest/gtest.h>

#include "fake/fake_backends.hpp"
#include "io/gpio_outputs.hpp"
#include "io/pulse_queue.hpp"

namespace {

using namespace hc::app::io;
using hc::drivers::FakeClock;
using hc::drivers::FakeGpio;

// Runs the outputs like the GPIO thread does, with a 1 ms tick, for duration_us.
void run_for(GpioOutputs& o, FakeClock& clk, std::uint64_t duration_us, bool healthy = true, bool alive = true) {
  const std::uint64_t end = clk.now_us() + duration_us;
  while (clk.now_us() < end) {
    o.step(clk.now_us(), healthy, alive);
    clk.advance_us(1000);
  }
}

TEST(IoPulseQueue, OnePulseHasTheConfiguredWidth) {
  PulseQueue q;
  q.configure(100000, 50000);
  EXPECT_FALSE(q.tick(0));
  q.request();
  EXPECT_TRUE(q.tick(10));
  EXPECT_TRUE(q.tick(100009));
  EXPECT_FALSE(q.tick(100010));
  EXPECT_EQ(q.emitted(), 1u);
  EXPECT_EQ(q.pending(), 0u);
}

TEST(IoPulseQueue, BurstIsSpacedByTheGapAndNothingIsLost) {
  FakeClock clk;
  FakeGpio gpio(4, clk);
  GpioOutputsConfig c;
  c.pulse_index[0][0] = 0;
  c.pulse_index[0][1] = 1;
  c.pulse_us = 100000;
  c.gap_us = 60000;
  GpioOutputs o(gpio, c);
  for (int i = 0; i < 5; ++i) o.pulse(0, hc::fw::Direction::in);
  o.pulse(0, hc::fw::Direction::out);
  run_for(o, clk, 2000000);
  int rises_in = 0, rises_out = 0;
  std::uint64_t last_rise = 0, last_fall = 0;
  for (const auto& e : gpio.edges()) {
    if (e.index == 1 && e.level) ++rises_out;
    if (e.index != 0) continue;
    if (e.level) {
      if (rises_in > 0) {
        EXPECT_GE(e.t_us - last_fall, 60000u) << "gap shorter than gpio.gap_ms";
      }
      last_rise = e.t_us;
      ++rises_in;
    } else {
      EXPECT_GE(e.t_us - last_rise, 100000u) << "pulse shorter than gpio.pulse_ms";
      EXPECT_LE(e.t_us - last_rise, 102000u) << "pulse much longer than gpio.pulse_ms";
      last_fall = e.t_us;
    }
  }
  EXPECT_EQ(rises_in, 5);
  EXPECT_EQ(rises_out, 1);
  EXPECT_FALSE(gpio.level(0));
  EXPECT_EQ(o.overflows(), 0u);
}

TEST(IoPulseQueue, OverflowPastCapacityIsCountedNotStored) {
  PulseQueue q;
  q.configure(1000, 1000);
  q.request(PulseQueue::kCapacity + 10);
  EXPECT_TRUE(q.tick(0));
  EXPECT_EQ(q.overflows(), 10u);
  EXPECT_EQ(q.pending(), PulseQueue::kCapacity - 1);
  std::uint64_t t = 0;
  std::uint32_t rises = 1;
  bool prev = true;
  for (int i = 0; i < 2000000 && q.pending() + (prev ? 1 : 0) > 0; ++i) {
    t += 100;
    const bool lvl = q.tick(t);
    if (lvl && !prev) ++rises;
    prev = lvl;
  }
  EXPECT_EQ(rises, PulseQueue::kCapacity);  // exactly the queue's worth came out
  EXPECT_EQ(q.overflows(), 10u);
}

TEST(IoGpioOutputs, RelayIsFailSafeAndLedBlinksAt1Hz) {
  FakeClock clk;
  FakeGpio gpio(3, clk);
  GpioOutputsConfig c;
  c.relay_index = 0;
  c.led_index = 1;
  GpioOutputs o(gpio, c);
  run_for(o, clk, 3000000);
  EXPECT_TRUE(gpio.level(0)) << "healthy: relay energised";
  int led_edges = 0;
  for (const auto& e : gpio.edges()) led_edges += e.index == 1;
  EXPECT_GE(led_edges, 5);  // 3 s at one toggle per 500 ms
  EXPECT_LE(led_edges, 7);
  run_for(o, clk, 100000, /*healthy=*/false);
  EXPECT_FALSE(gpio.level(0)) << "fault: relay released";
  run_for(o, clk, 100000, true);
  EXPECT_TRUE(gpio.level(0));
  const auto before = gpio.edges().size();
  run_for(o, clk, 2000000, true, /*alive=*/false);
  EXPECT_FALSE(gpio.level(1)) << "main loop stopped: LED off";
  EXPECT_LE(gpio.edges().size(), before + 1);
  o.safe_state();
  EXPECT_FALSE(gpio.level(0));
}

TEST(IoGpioOutputs, UnconfiguredOutputsIgnorePulses) {
  FakeClock clk;
  FakeGpio gpio(1, clk);
  GpioOutputsConfig c;
  GpioOutputs o(gpio, c);
  o.pulse(0, hc::fw::Direction::in);
  o.pulse(99, hc::fw::Direction::in);
  o.pulse(-1, hc::fw::Direction::out);
  run_for(o, clk, 500000);
  EXPECT_TRUE(gpio.edges().empty());
  EXPECT_EQ(o.pending(), 0u);
}

}  // namespace
