// drivers/gpio/gpiod_bank.hpp — GpioBank on the Linux GPIO character device through libgpiod (1.6 API).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hal/gpio.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace hc::drivers {

// Index i of the bank is line offsets[i] of `chip` (a name such as "gpiochip0", a number or a
// /dev path), requested as an output with consumer "headcount", initially inactive.
// active_low inverts every line in the kernel (GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW).
// open() allocates (libgpiod objects); set() is one ioctl, no allocation.
class GpiodBank final : public hal::GpioBank {
 public:
  GpiodBank(std::string chip, std::vector<unsigned> offsets, bool active_low)
      : chip_name_(std::move(chip)), offsets_(std::move(offsets)), active_low_(active_low) {}
  ~GpiodBank() override { close(); }
  hal::Status open() override;
  std::uint32_t count() const override { return static_cast<std::uint32_t>(offsets_.size()); }
  hal::Status set(std::uint32_t index, bool active) override;
  void close() override;
  const char* name() const override { return "gpiod"; }
  const std::string& error() const { return error_; }  // why open() failed

 private:
  std::string chip_name_;
  std::vector<unsigned> offsets_;
  bool active_low_;
  gpiod_chip* chip_ = nullptr;
  std::vector<gpiod_line*> lines_;
  std::string error_;
};

}  // namespace hc::drivers
