// hal/watchdog.hpp — a hardware or service-manager watchdog the main loop must kick.
#pragma once
#include <cstdint>
#include "hal/status.hpp"

namespace hc::hal {

class Watchdog {
 public:
  virtual ~Watchdog() = default;
  [[nodiscard]] virtual Status start(std::uint32_t timeout_ms) = 0;
  [[nodiscard]] virtual Status kick() = 0;
  virtual void stop() = 0;
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace hc::hal
