// drivers/linux/tty_serial.hpp — the console byte stream on stdio or on a tty device (raw mode, 8N1).
#pragma once
#include <string>

#include "hal/serial.hpp"

namespace hc::drivers {

// device "stdio" reads stdin and writes stdout; otherwise a tty path opened in raw mode at `baud`.
class TtySerial final : public hal::SerialPort {
 public:
  TtySerial(std::string device, std::uint32_t baud) : device_(std::move(device)), baud_(baud) {}
  ~TtySerial() override { close(); }
  hal::Status open() override;
  hal::Status read(std::uint8_t* buf, std::size_t capacity, std::size_t& n_read, std::uint32_t timeout_ms) override;
  hal::Status write(const std::uint8_t* buf, std::size_t n) override;
  void close() override;
  const char* name() const override { return device_.c_str(); }

 private:
  std::string device_;
  std::uint32_t baud_;
  int in_fd_ = -1;
  int out_fd_ = -1;
  bool owns_fd_ = false;
};

// Maps a numeric baud rate to a termios speed constant; 0 when unsupported.
unsigned tty_speed(std::uint32_t baud);

}  // namespace hc::drivers
