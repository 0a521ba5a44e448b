// hal/clock.hpp — monotonic time and sleeping.
#pragma once
#include <cstdint>

namespace hc::hal {

// Thread safety: all methods may be called from any thread. now_us() never goes backwards.
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual std::uint64_t now_us() const = 0;
  virtual void sleep_us(std::uint64_t duration_us) = 0;
  // Wall-clock seconds since local midnight, for the midnight counter reset; -1 if unknown.
  [[nodiscard]] virtual std::int32_t local_seconds_of_day() const = 0;
};

}  // namespace hc::hal
