// drivers/fake/fake_backends.hpp — scriptable in-memory backends for tests: they record what was done to them.
#pragma once
#include <array>
#include <atomic>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/gpio.hpp"
#include "hal/serial.hpp"
#include "hal/storage.hpp"
#include "hal/watchdog.hpp"

namespace hc::drivers {

// A clock that only moves when told to (sleep_us advances it). Atomic: a test thread advances or
// reads it while the appliance's threads sleep on it.
class FakeClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_us_.load(); }
  void sleep_us(std::uint64_t d) override { now_us_ += d; }
  std::int32_t local_seconds_of_day() const override {
    return static_cast<std::int32_t>((day_offset_s_.load() + now_us_.load() / 1000000) % 86400);
  }
  void advance_us(std::uint64_t d) { now_us_ += d; }
  void set_day_offset_s(std::uint64_t s) { day_offset_s_ = s; }

 private:
  std::atomic<std::uint64_t> now_us_{0};
  std::atomic<std::uint64_t> day_offset_s_{0};
};

// Records every level change with the time it happened. Edge storage is reserved up front
// (capacity edges); when full, further edges are counted in `overflow` and not stored.
class FakeGpio final : public hal::GpioBank {
 public:
  struct Edge {
    std::uint64_t t_us;
    std::uint32_t index;
    bool level;
  };
  FakeGpio(std::uint32_t count, const hal::Clock& clock, std::size_t capacity = 4096)
      : count_(count), clock_(clock), levels_(count, false) {
    edges_.reserve(capacity);
  }
  hal::Status open() override { return hal::Status::ok; }
  std::uint32_t count() const override { return count_; }
  hal::Status set(std::uint32_t index, bool level) override {
    if (index >= count_) return hal::Status::invalid_argument;
    if (levels_[index] == level) return hal::Status::ok;
    levels_[index] = level;
    if (edges_.size() < edges_.capacity()) {
      edges_.push_back({clock_.now_us(), index, level});
    } else {
      ++overflow;
    }
    return hal::Status::ok;
  }
  void close() override {}
  const char* name() const override { return "fake"; }
  bool level(std::uint32_t index) const { return index < count_ && levels_[index]; }
  const std::vector<Edge>& edges() const { return edges_; }
  std::size_t overflow = 0;

 private:
  std::uint32_t count_;
  const hal::Clock& clock_;
  std::vector<bool> levels_;
  std::vector<Edge> edges_;
};

// A serial port fed from a string; everything written is appended to `output`.
class FakeSerial final : public hal::SerialPort {
 public:
  hal::Status open() override { return hal::Status::ok; }
  hal::Status read(std::uint8_t* buf, std::size_t cap, std::size_t& n, std::uint32_t) override {
    n = 0;
    while (n < cap && pos_ < input_.size()) buf[n++] = static_cast<std::uint8_t>(input_[pos_++]);
    return n ? hal::Status::ok : hal::Status::timeout;
  }
  hal::Status write(const std::uint8_t* buf, std::size_t n) override {
    output.append(reinterpret_cast<const char*>(buf), n);
    return hal::Status::ok;
  }
  void close() override {}
  const char* name() const override { return "fake"; }
  void feed(const std::string& bytes) { input_ += bytes; }
  std::string output;

 private:
  std::string input_;
  std::size_t pos_ = 0;
};

// Records in memory; `fail_writes` makes every write report io_error (storage fault tests).
class FakeStorage final : public hal::Storage {
 public:
  hal::Status open() override { return hal::Status::ok; }
  hal::Status write_record(const char* name, const std::uint8_t* data, std::size_t n) override {
    if (fail_writes) return hal::Status::io_error;
    records[name].assign(data, data + n);
    ++writes;
    return hal::Status::ok;
  }
  hal::Status read_record(const char* name, std::uint8_t* buf, std::size_t cap, std::size_t& n) override {
    n = 0;
    auto it = records.find(name);
    if (it == records.end()) return hal::Status::no_device;
    if (it->second.size() > cap) return hal::Status::no_space;
    std::memcpy(buf, it->second.data(), it->second.size());
    n = it->second.size();
    return hal::Status::ok;
  }
  const char* name() const override { return "fake"; }
  std::map<std::string, std::vector<std::uint8_t>> records;
  bool fail_writes = false;
  int writes = 0;
};

class FakeWatchdog final : public hal::Watchdog {
 public:
  hal::Status start(std::uint32_t timeout_ms) override {
    timeout_ms_ = timeout_ms;
    started = true;
    return hal::Status::ok;
  }
  hal::Status kick() override {
    ++kicks;
    return hal::Status::ok;
  }
  void stop() override { started = false; }
  const char* name() const override { return "fake"; }
  bool started = false;
  int kicks = 0;

 private:
  std::uint32_t timeout_ms_ = 0;
};

// A camera that serves frames a test put in, then end_of_stream (or no_device if `unplugged`).
class FakeCamera final : public hal::StereoCamera {
 public:
  FakeCamera(const hal::CameraInfo& info) : info_(info) {}
  hal::Status open() override { return unplugged ? hal::Status::no_device : hal::Status::ok; }
  hal::Status info(hal::CameraInfo& out) const override {
    out = info_;
    return hal::Status::ok;
  }
  hal::Status grab(hal::StereoFrame& f, std::uint32_t) override {
    if (unplugged) return hal::Status::no_device;
    if (next_ >= frames.size()) return hal::Status::end_of_stream;
    const auto& [l, r] = frames[next_];
    std::size_t row = static_cast<std::size_t>(info_.width) * hal::bytes_per_pixel(info_.format);
    if (f.left.capacity_bytes < row * info_.height || f.right.capacity_bytes < row * info_.height)
      return hal::Status::no_space;
    for (int y = 0; y < info_.height; ++y) {
      std::memcpy(f.left.data + y * f.left.stride_bytes, l.data() + y * row, row);
      std::memcpy(f.right.data + y * f.right.stride_bytes, r.data() + y * row, row);
    }
    f.left.width = f.right.width = info_.width;
    f.left.height = f.right.height = info_.height;
    f.left.format = f.right.format = info_.format;
    f.sequence = static_cast<std::uint32_t>(next_);
    f.timestamp_us = static_cast<std::uint64_t>(next_) * 33333;
    ++next_;
    return hal::Status::ok;
  }
  void close() override {}
  const char* name() const override { return "fake"; }
  std::vector<std::pair<std::vector<std::uint8_t>, std::vector<std::uint8_t>>> frames;
  bool unplugged = false;

 private:
  hal::CameraInfo info_;
  std::size_t next_ = 0;
};

}  // namespace hc::drivers
