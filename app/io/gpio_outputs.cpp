// app/io/gpio_outputs.cpp — drives pulse lines from their queues, the relay from health, the LED from a 1 Hz clock.
#include "io/gpio_outputs.hpp"

namespace hc::app::io {

GpioOutputs::GpioOutputs(hal::GpioBank& bank, const GpioOutputsConfig& cfg) : bank_(bank), cfg_(cfg) {
  for (auto& l : levels_) l = -1;
  for (auto& line : queues_) {
    for (auto& q : line) q.configure(cfg.pulse_us, cfg.gap_us);
  }
}

void GpioOutputs::pulse(int line, fw::Direction d) {
  if (line < 0 || line >= hc::cap::kMaxLines) return;
  const int dir = d == fw::Direction::in ? 0 : 1;
  if (cfg_.pulse_index[line][dir] < 0) return;
  queues_[line][dir].request(1);
}

void GpioOutputs::drive(int index, bool level) {
  if (index < 0 || index >= hc::board::kMaxGpioLines) return;
  const std::int8_t want = level ? 1 : 0;
  if (levels_[index] == want) return;
  if (bank_.set(static_cast<std::uint32_t>(index), level) == hal::Status::ok) {
    levels_[index] = want;
  } else {
    set_errors_.fetch_add(1);
    levels_[index] = -1;  // unknown: retried on the next step
  }
}

std::uint64_t GpioOutputs::step(std::uint64_t now_us, bool healthy, bool alive) {
  std::uint64_t next = now_us + kHeartbeatHalfPeriodUs;
  for (int l = 0; l < hc::cap::kMaxLines; ++l) {
    for (int d = 0; d < 2; ++d) {
      const int idx = cfg_.pulse_index[l][d];
      if (idx < 0) continue;
      drive(idx, queues_[l][d].tick(now_us));
      const std::uint64_t e = queues_[l][d].next_event_us(now_us);
      if (e < next) next = e;
    }
  }
  drive(cfg_.relay_index, healthy);
  if (alive) {
    if (now_us >= led_toggle_us_) {
      led_on_ = !led_on_;
      led_toggle_us_ = now_us + kHeartbeatHalfPeriodUs;
    }
    if (led_toggle_us_ < next) next = led_toggle_us_;
  } else {
    led_on_ = false;
  }
  drive(cfg_.led_index, led_on_);
  return next;
}

void GpioOutputs::safe_state() {
  drive(cfg_.relay_index, false);
  drive(cfg_.led_index, false);
  led_on_ = false;
  for (int l = 0; l < hc::cap::kMaxLines; ++l) {
    for (int d = 0; d < 2; ++d) drive(cfg_.pulse_index[l][d], false);
  }
}

std::uint32_t GpioOutputs::overflows() const {
  std::uint32_t n = 0;
  for (const auto& line : queues_) {
    for (const auto& q : line) n += q.overflows();
  }
  return n;
}

std::uint32_t GpioOutputs::pending() const {
  std::uint32_t n = 0;
  for (const auto& line : queues_) {
    for (const auto& q : line) n += q.pending();
  }
  return n;
}

}  // namespace hc::app::io
