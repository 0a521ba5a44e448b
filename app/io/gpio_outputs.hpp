// app/io/gpio_outputs.hpp — count pulses per line and direction, the fail-safe fault relay and the heartbeat LED.
#pragma once
#include <atomic>
#include <cstdint>

#include "firmware/capacity.hpp"
#include "firmware/pipeline.hpp"
#include "hal/gpio.hpp"
#include "io/pulse_queue.hpp"

namespace hc::app::io {

struct GpioOutputsConfig {
  int pulse_index[hc::cap::kMaxLines][2];  // bank index for [line][direction]; -1 = no output
  int relay_index = -1;                    // energised (active) = healthy
  int led_index = -1;
  std::uint32_t pulse_us = 100000;
  std::uint32_t gap_us = 100000;
  GpioOutputsConfig() {
    for (auto& l : pulse_index) l[0] = l[1] = -1;
  }
};

inline constexpr std::uint64_t kHeartbeatHalfPeriodUs = 500000;  // 1 Hz blink

// pulse() is the producer side (vision thread, lock-free). step() and safe_state() run on the
// GPIO thread only; they write each line only when its level changes. No allocation.
class GpioOutputs {
 public:
  GpioOutputs(hal::GpioBank& bank, const GpioOutputsConfig& cfg);
  void pulse(int line, fw::Direction d);
  // Drives every line for now_us: relay = healthy, LED blinking while alive (off otherwise).
  // Returns when step() next needs to run.
  std::uint64_t step(std::uint64_t now_us, bool healthy, bool alive);
  // Relay released, LED and pulse lines inactive (shutdown, fault).
  void safe_state();
  std::uint32_t overflows() const;
  std::uint32_t set_errors() const { return set_errors_.load(); }
  std::uint32_t pending() const;  // GPIO thread / tests only (reads consumer state)

 private:
  void drive(int index, bool level);

  hal::GpioBank& bank_;
  GpioOutputsConfig cfg_;
  PulseQueue queues_[hc::cap::kMaxLines][2];
  std::int8_t levels_[hc::board::kMaxGpioLines];  // -1 unknown, 0, 1
  std::uint64_t led_toggle_us_ = 0;
  bool led_on_ = false;
  std::atomic<std::uint32_t> set_errors_{0};
};

}  // namespace hc::app::io
