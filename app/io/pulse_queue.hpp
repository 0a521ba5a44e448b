// app/io/pulse_queue.hpp — one pulse output: counted pulses queued, emitted with a fixed width and a minimum gap.
#pragma once
#include <atomic>
#include <cstdint>

namespace hc::app::io {

// The producer (vision thread) adds pulses with request(); the consumer (GPIO thread) calls
// tick() and drives the line to the level it returns. The queue is a pair of counters, so
// request() is lock-free and never blocks. Capacity kCapacity pending pulses: when more are
// waiting, the excess beyond kCapacity is dropped and counted in overflows() (visible over
// Modbus and on the console); the line keeps its width/gap timing whatever the burst.
// pending() and emitted() read consumer state: call them on the consumer thread (or in tests).
class PulseQueue {
 public:
  static constexpr std::uint32_t kCapacity = 256;

  void configure(std::uint32_t width_us, std::uint32_t gap_us) {
    width_us_ = width_us;
    gap_us_ = gap_us;
  }
  void request(std::uint32_t n = 1) { requested_.fetch_add(n, std::memory_order_release); }

  // Level the output must have at now_us. A pulse starts only when the previous one ended at
  // least gap_us ago; it lasts width_us (longer only if the consumer wakes late).
  bool tick(std::uint64_t now_us) {
    if (active_) {
      if (now_us < end_us_) return true;
      active_ = false;
      ready_us_ = now_us + gap_us_;  // the gap is measured from the real falling edge
    }
    const std::uint32_t req = requested_.load(std::memory_order_acquire);
    std::uint32_t pending = req - served_;
    if (pending > kCapacity) {
      overflows_.fetch_add(pending - kCapacity, std::memory_order_relaxed);
      served_ += pending - kCapacity;
      pending = kCapacity;
    }
    if (pending > 0 && now_us >= ready_us_) {
      ++served_;
      ++emitted_;
      active_ = true;
      end_us_ = now_us + width_us_;
      return true;
    }
    return false;
  }
  // When tick() next needs to run (for sleeping); now_us + a long time when idle.
  std::uint64_t next_event_us(std::uint64_t now_us) const {
    if (active_) return end_us_;
    if (requested_.load(std::memory_order_acquire) != served_) return ready_us_ > now_us ? ready_us_ : now_us;
    return now_us + 1000000u;
  }
  std::uint32_t pending() const { return requested_.load(std::memory_order_acquire) - served_; }
  std::uint32_t overflows() const { return overflows_.load(std::memory_order_relaxed); }
  std::uint32_t emitted() const { return emitted_; }

 private:
  std::uint32_t width_us_ = 100000;
  std::uint32_t gap_us_ = 100000;
  std::atomic<std::uint32_t> requested_{0};  // written by the producer only
  std::atomic<std::uint32_t> overflows_{0};
  std::uint32_t served_ = 0;                 // consumer-owned from here on
  std::uint32_t emitted_ = 0;
  bool active_ = false;
  std::uint64_t end_us_ = 0;
  std::uint64_t ready_us_ = 0;
};

}  // namespace hc::app::io
