// drivers/null/null_backends.hpp — empty backends for every HAL interface, for boards that lack a device.
#pragma once
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/gpio.hpp"
#include "hal/serial.hpp"
#include "hal/storage.hpp"
#include "hal/watchdog.hpp"

namespace hc::drivers {

// A camera that is never there: open() succeeds, grab() always reports no_device.
class NullCamera final : public hal::StereoCamera {
 public:
  hal::Status open() override { return hal::Status::ok; }
  hal::Status info(hal::CameraInfo& out) const override {
    out = hal::CameraInfo{};
    return hal::Status::not_supported;
  }
  hal::Status grab(hal::StereoFrame&, std::uint32_t) override { return hal::Status::no_device; }
  void close() override {}
  const char* name() const override { return "null"; }
};

// Accepts every write and discards it.
class NullGpio final : public hal::GpioBank {
 public:
  explicit NullGpio(std::uint32_t count = 0) : count_(count) {}
  hal::Status open() override { return hal::Status::ok; }
  std::uint32_t count() const override { return count_; }
  hal::Status set(std::uint32_t index, bool) override {
    return index < count_ ? hal::Status::ok : hal::Status::invalid_argument;
  }
  void close() override {}
  const char* name() const override { return "null"; }

 private:
  std::uint32_t count_;
};

// Reads nothing (timeout), discards writes.
class NullSerial final : public hal::SerialPort {
 public:
  hal::Status open() override { return hal::Status::ok; }
  hal::Status read(std::uint8_t*, std::size_t, std::size_t& n, std::uint32_t) override {
    n = 0;
    return hal::Status::timeout;
  }
  hal::Status write(const std::uint8_t*, std::size_t) override { return hal::Status::ok; }
  void close() override {}
  const char* name() const override { return "null"; }
};

// Stores nothing; every read reports that the record does not exist.
class NullStorage final : public hal::Storage {
 public:
  hal::Status open() override { return hal::Status::ok; }
  hal::Status write_record(const char*, const std::uint8_t*, std::size_t) override { return hal::Status::ok; }
  hal::Status read_record(const char*, std::uint8_t*, std::size_t, std::size_t& n) override {
    n = 0;
    return hal::Status::no_device;
  }
  const char* name() const override { return "null"; }
};

class NullWatchdog final : public hal::Watchdog {
 public:
  hal::Status start(std::uint32_t) override { return hal::Status::ok; }
  hal::Status kick() override { return hal::Status::ok; }
  void stop() override {}
  const char* name() const override { return "none"; }
};

}  // namespace hc::drivers
