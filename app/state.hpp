// app/state.hpp — what the appliance publishes each frame: status bits, totals, tracks (read by Modbus, console, GPIO).
#pragma once
#include <cstdint>

#include "firmware/capacity.hpp"
#include "firmware/pipeline.hpp"

namespace hc::app {

// Status bits, as Modbus input register 2 and the console show them.
enum StatusBit : std::uint16_t {
  kStatusRunning = 1u << 0,
  kStatusCameraFault = 1u << 1,
  kStatusDegraded = 1u << 2,      // running, but something is not right (dropped frames, overflowed queue, slow)
  kStatusConfigError = 1u << 3,
  kStatusStorageFault = 1u << 4,
  kStatusBackgroundLearning = 1u << 5,
};

struct LineTotals {
  std::uint32_t in = 0;
  std::uint32_t out = 0;
};

// Fault and event counters, visible on the console and over Modbus.
struct FaultCounters {
  std::uint32_t camera_timeouts = 0;
  std::uint32_t camera_disconnects = 0;
  std::uint32_t camera_reopens = 0;
  std::uint32_t frames_dropped = 0;
  std::uint32_t pipeline_overruns = 0;  // a frame took longer than the frame period
  std::uint32_t measurements_dropped = 0;  // person candidates beyond the tracker's measurement table
  std::uint32_t tracks_not_started = 0;    // new people not tracked: the track table was full
  std::uint32_t tracks_bad_covariance = 0; // tracks dropped for a non-positive or saturated covariance
  std::uint32_t label_overflow_frames = 0; // frames whose label or region table was full (pixels or regions lost)
  std::uint32_t storage_errors = 0;
  std::uint32_t gpio_queue_overflows = 0;
  std::uint32_t modbus_refused = 0;
  std::uint32_t modbus_bad_frames = 0;    // malformed, truncated or too slow requests (TCP + RTU)
  std::uint32_t modbus_slow_readers = 0;  // TCP clients dropped for not taking their replies
  std::uint32_t modbus_accept_failures = 0;  // TCP accept() out of descriptors or memory
  std::uint32_t modbus_idle_closed = 0;      // TCP clients disconnected for sending nothing for idle_timeout_s
  std::uint32_t console_errors = 0;
};

// One consistent picture of the appliance, copied whole (no pointers inside).
struct Snapshot {
  std::uint16_t status_bits = 0;
  std::uint32_t uptime_s = 0;
  std::uint32_t frames = 0;       // frames processed since start
  std::uint16_t fps_x100 = 0;
  std::uint16_t people_tracked = 0;
  std::uint8_t n_lines = 0;
  std::uint8_t n_zones = 0;
  LineTotals lines[hc::cap::kMaxLines];
  std::uint16_t zone_occupancy[hc::cap::kMaxZones] = {};
  std::uint16_t n_tracks = 0;     // confirmed tracks in `tracks`
  fw::TrackReport tracks[hc::cap::kMaxTracks];
  FaultCounters faults;
  std::uint64_t peak_rss_kb = 0;
};

}  // namespace hc::app
