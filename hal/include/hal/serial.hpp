// hal/serial.hpp — a bidirectional byte stream (the diagnostics console: a UART, a pty or stdio).
#pragma once
#include <cstddef>
#include <cstdint>
#include "hal/status.hpp"

namespace hc::hal {

// Thread safety: one reader and one writer thread. read() returns within timeout_ms with
// n_read == 0 and Status::timeout when nothing arrived; it never blocks longer.
class SerialPort {
 public:
  virtual ~SerialPort() = default;
  [[nodiscard]] virtual Status open() = 0;
  [[nodiscard]] virtual Status read(std::uint8_t* buf, std::size_t capacity, std::size_t& n_read,
                                    std::uint32_t timeout_ms) = 0;
  [[nodiscard]] virtual Status write(const std::uint8_t* buf, std::size_t n) = 0;
  virtual void close() = 0;
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace hc::hal
