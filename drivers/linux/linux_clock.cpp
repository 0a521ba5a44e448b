// drivers/linux/linux_clock.cpp — CLOCK_MONOTONIC time and local wall-clock seconds of the day.
#include "linux/linux_clock.hpp"

#include <ctime>

namespace hc::drivers {

std::uint64_t monotonic_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

std::uint64_t LinuxClock::now_us() const { return monotonic_now_us(); }

void LinuxClock::sleep_us(std::uint64_t duration_us) {
  timespec ts{static_cast<time_t>(duration_us / 1000000u), static_cast<long>((duration_us % 1000000u) * 1000u)};
  while (nanosleep(&ts, &ts) != 0) {
  }
}

std::int32_t LinuxClock::local_seconds_of_day() const {
  time_t now = time(nullptr);
  tm local{};
  if (!localtime_r(&now, &local)) return -1;
  return local.tm_hour * 3600 + local.tm_min * 60 + local.tm_sec;
}

}  // namespace hc::drivers
