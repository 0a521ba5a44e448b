// drivers/linux/tty_serial.cpp — the console byte stream on stdio or on a tty device.
#include "linux/tty_serial.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>

namespace hc::drivers {

unsigned tty_speed(std::uint32_t baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return 0;
  }
}

hal::Status TtySerial::open() {
  if (device_ == "stdio") {
    in_fd_ = STDIN_FILENO;
    out_fd_ = STDOUT_FILENO;
    owns_fd_ = false;
    return hal::Status::ok;
  }
  unsigned speed = tty_speed(baud_);
  if (speed == 0) return hal::Status::invalid_argument;
  int fd = ::open(device_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? hal::Status::no_device : hal::Status::io_error;
  termios t{};
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
    tcsetattr(fd, TCSANOW, &t);
  }
  in_fd_ = out_fd_ = fd;
  owns_fd_ = true;
  return hal::Status::ok;
}

hal::Status TtySerial::read(std::uint8_t* buf, std::size_t capacity, std::size_t& n_read, std::uint32_t timeout_ms) {
  n_read = 0;
  if (in_fd_ < 0) return hal::Status::no_device;
  pollfd p{in_fd_, POLLIN, 0};
  int r = ::poll(&p, 1, static_cast<int>(timeout_ms));
  if (r == 0) return hal::Status::timeout;
  if (r < 0) return errno == EINTR ? hal::Status::timeout : hal::Status::io_error;
  if (p.revents & (POLLERR | POLLNVAL)) return hal::Status::io_error;
  ssize_t n = ::read(in_fd_, buf, capacity);
  if (n < 0) return (errno == EAGAIN || errno == EINTR) ? hal::Status::timeout : hal::Status::io_error;
  if (n == 0) return hal::Status::end_of_stream;  // stdin closed / hangup
  n_read = static_cast<std::size_t>(n);
  return hal::Status::ok;
}

hal::Status TtySerial::write(const std::uint8_t* buf, std::size_t n) {
  if (out_fd_ < 0) return hal::Status::no_device;
  int spins = 0;
  while (n > 0) {
    ssize_t w = ::write(out_fd_, buf, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN && ++spins < 100) {
        pollfd p{out_fd_, POLLOUT, 0};
        ::poll(&p, 1, 10);
        continue;
      }
      return hal::Status::io_error;
    }
    buf += w;
    n -= static_cast<std::size_t>(w);
  }
  return hal::Status::ok;
}

void TtySerial::close() {
  if (owns_fd_ && in_fd_ >= 0) ::close(in_fd_);
  in_fd_ = out_fd_ = -1;
  owns_fd_ = false;
}

}  // namespace hc::drivers
