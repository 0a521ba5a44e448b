// app/event_log.hpp — a fixed ring of recent events and faults for the console's `log` command.
#pragma once
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <mutex>

namespace hc::app {

// Capacity kEntries; when full the oldest entry is overwritten (and `overwritten()` counts it).
// Thread safety: add() and copy_out() may be called from any thread. add() never allocates.
class EventLog {
 public:
  static constexpr int kEntries = 128;
  static constexpr int kTextBytes = 96;
  struct Entry {
    std::uint64_t t_us = 0;
    char level = 'I';  // I info, W warning, E error/fault
    char text[kTextBytes] = {};
  };

  void add(std::uint64_t t_us, char level, const char* fmt, ...) __attribute__((format(printf, 4, 5))) {
    std::lock_guard<std::mutex> lock(mu_);
    Entry& e = ring_[head_ % kEntries];
    e.t_us = t_us;
    e.level = level;
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(e.text, sizeof e.text, fmt, ap);
    va_end(ap);
    if (count_ == kEntries) ++overwritten_;
    else ++count_;
    ++head_;
  }
  // Copies up to max entries, oldest first; returns how many.
  int copy_out(Entry* out, int max) const {
    std::lock_guard<std::mutex> lock(mu_);
    int n = count_ < max ? count_ : max;
    for (int i = 0; i < n; ++i) out[i] = ring_[(head_ - static_cast<std::uint32_t>(n) + static_cast<std::uint32_t>(i)) % kEntries];
    return n;
  }
  std::uint32_t overwritten() const {
    std::lock_guard<std::mutex> lock(mu_);
    return overwritten_;
  }

 private:
  mutable std::mutex mu_;
  Entry ring_[kEntries];
  std::uint32_t head_ = 0;
  int count_ = 0;
  std::uint32_t overwritten_ = 0;
};

}  // namespace hc::app
