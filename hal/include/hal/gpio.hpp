// hal/gpio.hpp — a bank of digital output lines (pulse outputs, fault relay, heartbeat LED).
#pragma once
#include <cstdint>
#include "hal/status.hpp"

namespace hc::hal {

// Lines are addressed by index 0..count()-1 in the order the board configured them.
// Thread safety: one thread. set() must not allocate and returns within microseconds.
class GpioBank {
 public:
  virtual ~GpioBank() = default;
  [[nodiscard]] virtual Status open() = 0;
  [[nodiscard]] virtual std::uint32_t count() const = 0;
  [[nodiscard]] virtual Status set(std::uint32_t index, bool active) = 0;
  virtual void close() = 0;
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace hc::hal
