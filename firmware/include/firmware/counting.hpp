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

// A count line, in the camera frame (so lines on the two floors count separately).
// Geometry (the contract shared by the counter and the simulator's ground truth):
//  - P is the plane through p0, p1 and in_side (in_side a point on the floor beside the line,
//    so P approximates that floor without knowing the camera's tilt);
//  - n is the unit vector in P, perpendicular to p1 - p0, pointing toward in_side;
//  - for a position x (a person's centre of gravity): s = n.(x - p0) is the signed distance
//    to the line and t = (x - p0).(p1 - p0) / |p1 - p0|^2 the position along it.
// Per person and line a side is kept: "in" once s >= +hysteresis_mm, "out" once s <= -hysteresis_mm,
// unchanged in between. A change out -> in with 0 <= t <= 1 counts one "in", in -> out one
// "out". The first side a person is seen on is taken without counting. So lingering on the
// line or turning back inside the band counts nothing; crossing and coming back counts both.
struct CountLineDef {
  char name[kNameCapacity] = {};
  Vec3Mm p0, p1;
  Vec3Mm in_side;
  std::int32_t hysteresis_mm = 300;  // a track must be this far past the line to count
  std::int32_t min_height_mm = 0;    // tracks shorter than this are not counted (0 = off)
};

// An occupancy zone: an axis-aligned box in the camera frame; occupancy = number of confirmed
// people whose centre of gravity is inside (min <= x <= max per axis), so it is never negative.
struct ZoneDef {
  char name[kNameCapacity] = {};
  Vec3Mm min, max;
};

}  // namespace hc::fw
