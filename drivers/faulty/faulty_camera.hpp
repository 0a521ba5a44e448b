// drivers/faulty/faulty_camera.hpp — a fault-injecting wrapper over any camera: unplug, stall, garbage frames.
#pragma once
#include <array>
#include <memory>
#include <string_view>

#include "hal/camera.hpp"
#include "hal/clock.hpp"

namespace hc::drivers {

enum class FaultKind : std::uint8_t { unplug, stall, garbage };

// After `after_frames` good frames (counted from the end of the previous event), the fault
// starts: unplug = grab() and open() report no_device for `length` ms of the clock, and the
// handle stays dead until the owner reopens; stall = grab() blocks (sleeps on the clock up to
// its timeout) and reports timeout for `length` ms; garbage = `length` frames of noise.
struct FaultEvent {
  FaultKind kind = FaultKind::unplug;
  std::uint32_t after_frames = 0;
  std::uint32_t length = 0;  // ms (unplug, stall) or frames (garbage)
};

// A fixed schedule of at most kMaxEvents events. add() returns false when full (nothing stored).
struct FaultSchedule {
  static constexpr int kMaxEvents = 16;
  std::array<FaultEvent, kMaxEvents> events{};
  int count = 0;
  bool repeat = false;  // start over after the last event
  bool add(const FaultEvent& e) {
    if (count >= kMaxEvents) return false;
    events[static_cast<std::size_t>(count++)] = e;
    return true;
  }
};

// "KIND:AFTER:LENGTH[,KIND:AFTER:LENGTH...]", KIND = unplug|stall|garbage. false on a syntax
// error or more than kMaxEvents events; `bad` then points at the offending event.
bool parse_fault_schedule(std::string_view text, FaultSchedule& out, std::string_view& bad);

// Thread safety: as StereoCamera (one thread). No allocation after construction.
class FaultyCamera final : public hal::StereoCamera {
 public:
  FaultyCamera(std::unique_ptr<hal::StereoCamera> inner, hal::Clock& clock, const FaultSchedule& schedule)
      : inner_(std::move(inner)), clock_(clock), schedule_(schedule) {}
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override { return inner_->info(out); }
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override;
  const char* name() const override { return inner_->name(); }

  struct Counters {
    std::uint32_t unplugs = 0;
    std::uint32_t stalls = 0;
    std::uint32_t garbage_frames = 0;
    std::uint32_t opens = 0;         // successful open() calls
    std::uint32_t refused_opens = 0; // open() while unplugged
  };
  const Counters& counters() const { return counters_; }
  bool faulted() const { return active_; }

 private:
  void start_event(std::uint64_t now_us);
  void end_event();
  void scribble(hal::ImageBuffer& b);

  std::unique_ptr<hal::StereoCamera> inner_;
  hal::Clock& clock_;
  FaultSchedule schedule_;
  Counters counters_;
  int index_ = 0;
  std::uint32_t good_frames_ = 0;
  bool active_ = false;
  bool unplugged_ = false;  // the handle is dead until open() succeeds
  bool inner_open_ = false;
  std::uint64_t end_us_ = 0;
  std::uint32_t garbage_left_ = 0;
  std::uint32_t noise_ = 0x9e3779b9u;
};

}  // namespace hc::drivers
