// hc_board_profile.hpp (host-sim) — compile-time capacities for the host simulator board.
#pragma once

namespace hc::board {
inline constexpr const char* kName = "host-sim";
inline constexpr int kMaxWidth = 640;        // largest image the buffers hold, pixels
inline constexpr int kMaxHeight = 480;
inline constexpr int kMaxDisparity = 64;     // disparity search range, pixels (exclusive)
inline constexpr int kMaxTracks = 48;        // track table rows
inline constexpr int kMaxRegions = 256;      // labeled regions kept per frame
inline constexpr int kMaxMeasurements = 64;  // person candidates per frame offered to the tracker
inline constexpr int kMaxLines = 8;          // count lines
inline constexpr int kMaxZones = 8;          // occupancy zones
inline constexpr int kMaxGpioLines = 16;     // output lines
}  // namespace hc::board
