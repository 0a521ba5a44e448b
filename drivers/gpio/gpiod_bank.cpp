// drivers/gpio/gpiod_bank.cpp — libgpiod 1.6: open the chip, request each line as an output, set values.
#include "gpio/gpiod_bank.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cstring>

namespace hc::drivers {

hal::Status GpiodBank::open() {
  close();
  chip_ = gpiod_chip_open_lookup(chip_name_.c_str());
  if (!chip_) {
    error_ = "gpio chip '" + chip_name_ + "': " + std::strerror(errno);
    return errno == ENOENT ? hal::Status::no_device : hal::Status::io_error;
  }
  const int flags = active_low_ ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  for (unsigned off : offsets_) {
    gpiod_line* line = gpiod_chip_get_line(chip_, off);
    if (!line || gpiod_line_request_output_flags(line, "headcount", flags, 0) != 0) {
      error_ = "gpio chip '" + chip_name_ + "' line " + std::to_string(off) + ": " + std::strerror(errno);
      const hal::Status s = errno == EBUSY ? hal::Status::busy : hal::Status::io_error;
      close();
      return s;
    }
    lines_.push_back(line);
  }
  return hal::Status::ok;
}

hal::Status GpiodBank::set(std::uint32_t index, bool active) {
  if (index >= lines_.size()) return chip_ ? hal::Status::invalid_argument : hal::Status::no_device;
  return gpiod_line_set_value(lines_[index], active ? 1 : 0) == 0 ? hal::Status::ok : hal::Status::io_error;
}

void GpiodBank::close() {
  for (gpiod_line* l : lines_) gpiod_line_release(l);
  lines_.clear();
  if (chip_) gpiod_chip_close(chip_);
  chip_ = nullptr;
}

}  // namespace hc::drivers
