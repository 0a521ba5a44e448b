// drivers/linux/watchdogs.hpp — systemd's service watchdog (sd_notify protocol) and /dev/watchdog.
#pragma once
#include <string>

#include "hal/watchdog.hpp"

namespace hc::drivers {

// Speaks the sd_notify datagram protocol on $NOTIFY_SOCKET ("READY=1", "WATCHDOG=1"), no libsystemd.
class SystemdWatchdog final : public hal::Watchdog {
 public:
  hal::Status start(std::uint32_t timeout_ms) override;
  hal::Status kick() override;
  void stop() override;
  const char* name() const override { return "systemd"; }

 private:
  hal::Status notify(const char* msg);
  int fd_ = -1;
};

// The kernel watchdog device: writing keeps it alive, "V" before close disarms it.
class DevWatchdog final : public hal::Watchdog {
 public:
  explicit DevWatchdog(std::string device) : device_(std::move(device)) {}
  hal::Status start(std::uint32_t timeout_ms) override;
  hal::Status kick() override;
  void stop() override;
  const char* name() const override { return "dev"; }

 private:
  std::string device_;
  int fd_ = -1;
};

}  // namespace hc::drivers
