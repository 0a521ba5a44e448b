// firmware/capacity.hpp — the board's compile-time capacities, as the firmware sees them.
#pragma once
#include <hc_board_profile.hpp>  // pure constexpr data from board/<name>/include, chosen by CMake

namespace hc::cap {
inline constexpr int kMaxWidth = hc::board::kMaxWidth;
inline constexpr int kMaxHeight = hc::board::kMaxHeight;
inline constexpr int kMaxPixels = kMaxWidth * kMaxHeight;
inline constexpr int kMaxDisparity = hc::board::kMaxDisparity;
inline constexpr int kMaxTracks = hc::board::kMaxTracks;
inline constexpr int kMaxRegions = hc::board::kMaxRegions;
inline constexpr int kMaxMeasurements = hc::board::kMaxMeasurements;
inline constexpr int kMaxLines = hc::board::kMaxLines;
inline constexpr int kMaxZones = hc::board::kMaxZones;
static_assert(kMaxWidth > 0 && kMaxHeight > 0 && kMaxWidth <= 4096 && kMaxHeight <= 4096);
static_assert(kMaxDisparity > 0 && kMaxDisparity <= 256);
static_assert(kMaxTracks > 0 && kMaxMeasurements > 0 && kMaxLines > 0 && kMaxZones > 0);
}  // namespace hc::cap
