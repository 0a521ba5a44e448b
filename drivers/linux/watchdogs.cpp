// drivers/linux/watchdogs.cpp — systemd's service watchdog and /dev/watchdog.
#include "linux/watchdogs.hpp"

#include <fcntl.h>
#include <linux/watchdog.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace hc::drivers {

hal::Status SystemdWatchdog::start(std::uint32_t) {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (!path || !*path) return hal::Status::not_supported;  // not run by systemd
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return hal::Status::io_error;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path, sizeof(addr.sun_path) - 1);
  if (addr.sun_path[0] == '@') addr.sun_path[0] = '\0';  // abstract namespace
  socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + std::strlen(path));
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), len) != 0) {
    ::close(fd_);
    fd_ = -1;
    return hal::Status::io_error;
  }
  return notify("READY=1");
}

hal::Status SystemdWatchdog::notify(const char* msg) {
  if (fd_ < 0) return hal::Status::not_supported;
  return ::send(fd_, msg, std::strlen(msg), MSG_NOSIGNAL) >= 0 ? hal::Status::ok : hal::Status::io_error;
}

hal::Status SystemdWatchdog::kick() { return notify("WATCHDOG=1"); }

void SystemdWatchdog::stop() {
  if (fd_ >= 0) {
    (void)notify("STOPPING=1");
    ::close(fd_);
  }
  fd_ = -1;
}

hal::Status DevWatchdog::start(std::uint32_t timeout_ms) {
  fd_ = ::open(device_.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) return hal::Status::no_device;
  int timeout_s = static_cast<int>((timeout_ms + 999) / 1000);
  ::ioctl(fd_, WDIOC_SETTIMEOUT, &timeout_s);
  return hal::Status::ok;
}

hal::Status DevWatchdog::kick() {
  if (fd_ < 0) return hal::Status::not_supported;
  return ::ioctl(fd_, WDIOC_KEEPALIVE, 0) == 0 ? hal::Status::ok : hal::Status::io_error;
}

void DevWatchdog::stop() {
  if (fd_ >= 0) {
    (void)!::write(fd_, "V", 1);  // magic close: disarm on clean shutdown
    ::close(fd_);
  }
  fd_ = -1;
}

}  // namespace hc::drivers
