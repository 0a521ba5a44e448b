// drivers/linux/linux_clock.hpp — CLOCK_MONOTONIC time and local wall-clock seconds of the day.
#pragma once
#include "hal/clock.hpp"

namespace hc::drivers {

class LinuxClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override;
  void sleep_us(std::uint64_t duration_us) override;
  std::int32_t local_seconds_of_day() const override;
};

// A plain function over CLOCK_MONOTONIC, for per-stage timing in the pipeline.
std::uint64_t monotonic_now_us();

}  // namespace hc::drivers
