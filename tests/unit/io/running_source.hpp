// tests/unit/io/running_source.hpp — the Modbus servers' SnapshotSource for tests and fuzzers: a running appliance on the steady clock.
#pragma once
#include <chrono>
#include <cstdint>

#include "io/modbus_server.hpp"  // SnapshotSource
#include "io/register_map.hpp"

namespace hc::test {

// status = running; with_line: one count line at 12 in / 34 out (else none). now_us() is the steady
// clock, so the servers' idle and frame timeouts run in real time.
class RunningSource final : public hc::app::io::SnapshotSource {
 public:
  explicit RunningSource(bool with_line = false) : with_line_(with_line) {}
  hc::app::Snapshot snapshot() const override {
    hc::app::Snapshot s;
    s.status_bits = hc::app::kStatusRunning;
    if (with_line_) {
      s.n_lines = 1;
      s.lines[0] = {12, 34};
    }
    return s;
  }
  std::uint64_t now_us() const override {
    return static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
            .count());
  }

 private:
  bool with_line_;
};

}  // namespace hc::test
