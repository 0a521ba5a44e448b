// firmware/counting.hpp — count lines (3D segments in the camera frame) and occupancy zones.
#pragma once
#include <cstdint>

namespace hc::fw {

struct Vec3Mm {
  std::int32_t x_mm = 0;  // camera frame of the paper: x right, y down, z along the optical axis
  std::int32_t y_mm = 0;
  std::int32_t z_mm = 0;
};

inline constexpr int kNameCapacity = 24;  // bytes incl. terminator; longer names are rejected by config

// A count line: the vertical "curtain" over the 3D segment p0-p1 in the camera frame.
// `in_side` is a point on the side a person walks into to be counted "in".
struct CountLineDef {
  char name[kNameCapacity] = {};
  Vec3Mm p0, p1;
  Vec3Mm in_side;
  std::int32_t hysteresis_mm = 300;  // a track must be this far past the line to count
  std::int32_t min_height_mm = 0;    // tracks shorter than this are not counted (0 = off)
};

// An occupancy zone: an axis-aligned box in the camera frame.
struct ZoneDef {
  char name[kNameCapacity] = {};
  Vec3Mm min, max;
};

}  // namespace hc::fw
