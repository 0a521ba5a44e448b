// drivers/faulty/faulty_camera.cpp — scheduled unplug/stall/garbage faults over a real camera driver.
#include "faulty/faulty_camera.hpp"

namespace hc::drivers {

namespace {

bool parse_u32(std::string_view s, std::uint32_t& out) {
  if (s.empty() || s.size() > 9) return false;
  std::uint32_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint32_t>(c - '0');
  }
  out = v;
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool parse_fault_schedule(std::string_view text, FaultSchedule& out, std::string_view& bad) {
  FaultSchedule s;
  s.repeat = out.repeat;
  text = trim(text);
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view item = trim(text.substr(0, comma));
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
    bad = item;
    const std::size_t c1 = item.find(':');
    const std::size_t c2 = c1 == std::string_view::npos ? c1 : item.find(':', c1 + 1);
    if (c2 == std::string_view::npos) return false;
    const std::string_view kind = item.substr(0, c1);
    FaultEvent e;
    if (kind == "unplug") e.kind = FaultKind::unplug;
    else if (kind == "stall") e.kind = FaultKind::stall;
    else if (kind == "garbage") e.kind = FaultKind::garbage;
    else return false;
    if (!parse_u32(item.substr(c1 + 1, c2 - c1 - 1), e.after_frames) || !parse_u32(item.substr(c2 + 1), e.length))
      return false;
    if (!s.add(e)) return false;
  }
  bad = {};
  out = s;
  return true;
}

hal::Status FaultyCamera::open() {
  if (unplugged_) {
    if (clock_.now_us() < end_us_) {
      ++counters_.refused_opens;
      return hal::Status::no_device;
    }
    unplugged_ = false;
    end_event();
  }
  hal::Status s = inner_->open();
  inner_open_ = s == hal::Status::ok;
  if (inner_open_) ++counters_.opens;
  return s;
}

void FaultyCamera::close() {
  if (inner_open_) inner_->close();
  inner_open_ = false;
}

void FaultyCamera::start_event(std::uint64_t now_us) {
  const FaultEvent& e = schedule_.events[static_cast<std::size_t>(index_)];
  active_ = true;
  end_us_ = now_us + static_cast<std::uint64_t>(e.length) * 1000u;
  switch (e.kind) {
    case FaultKind::unplug:
      ++counters_.unplugs;
      unplugged_ = true;
      close();  // the device is gone: the driver's handle is dead
      break;
    case FaultKind::stall: ++counters_.stalls; break;
    case FaultKind::garbage:
      garbage_left_ = e.length;
      if (garbage_left_ == 0) end_event();
      break;
  }
}

void FaultyCamera::end_event() {
  active_ = false;
  good_frames_ = 0;
  ++index_;
  if (index_ >= schedule_.count && schedule_.repeat) index_ = 0;
}

void FaultyCamera::scribble(hal::ImageBuffer& b) {
  const std::uint32_t row = b.width * hal::bytes_per_pixel(b.format);
  for (std::uint32_t y = 0; y < b.height; ++y) {
    std::uint8_t* p = b.data + static_cast<std::size_t>(y) * b.stride_bytes;
    for (std::uint32_t x = 0; x < row; ++x) {
      noise_ ^= noise_ << 13;
      noise_ ^= noise_ >> 17;
      noise_ ^= noise_ << 5;
      p[x] = static_cast<std::uint8_t>(noise_);
    }
  }
}

hal::Status FaultyCamera::grab(hal::StereoFrame& into, std::uint32_t timeout_ms) {
  if (unplugged_ || !inner_open_) return hal::Status::no_device;
  const std::uint64_t now = clock_.now_us();
  if (!active_ && index_ < schedule_.count &&
      good_frames_ >= schedule_.events[static_cast<std::size_t>(index_)].after_frames) {
    start_event(now);
    if (unplugged_) return hal::Status::no_device;
  }
  if (active_) {
    const FaultEvent& e = schedule_.events[static_cast<std::size_t>(index_)];
    if (e.kind == FaultKind::stall) {
      if (now < end_us_) {
        const std::uint64_t wait_us = static_cast<std::uint64_t>(timeout_ms) * 1000u;
        clock_.sleep_us(end_us_ - now < wait_us ? end_us_ - now : wait_us);
        return hal::Status::timeout;
      }
      end_event();
    } else if (e.kind == FaultKind::garbage) {
      hal::Status s = inner_->grab(into, timeout_ms);
      if (s != hal::Status::ok) return s;
      scribble(into.left);
      scribble(into.right);
      ++counters_.garbage_frames;
      if (--garbage_left_ == 0) end_event();
      return hal::Status::ok;
    }
  }
  hal::Status s = inner_->grab(into, timeout_ms);
  if (s == hal::Status::ok) ++good_frames_;
  return s;
}

}  // namespace hc::drivers
