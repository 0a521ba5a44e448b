// drivers/sim/truth_rules.hpp — the count-line and zone rules of firmware/counting.hpp, applied to true positions.
#pragma once
#include <cstdint>

namespace hc::drivers::sim {

// A count line prepared for evaluation (firmware/counting.hpp): plane through p0, p1, in_side;
// n unit in that plane, perpendicular to p1 - p0, toward in_side.
struct LineGeom {
  double p0[3] = {}, p1[3] = {}, in_side[3] = {};  // camera frame, mm (as site.conf states them)
  double n[3] = {};
  double d[3] = {};   // p1 - p0
  double len2 = 1;    // |p1 - p0|^2
  std::int32_t hysteresis_mm = 300;
  std::int32_t min_height_mm = 0;
};

// Builds n, d, len2 from p0, p1, in_side. false when the three points are (nearly) collinear.
bool prepare_line(LineGeom& g);

// One frame of the counting rule for one person and one line, on the person's true centre of
// gravity x_mm (camera frame; rounded to whole mm first, as the firmware sees integer mm).
// side: 0 = not seen yet, +1 in, -1 out; updated in place. Returns +1 for a counted "in",
// -1 for a counted "out", 0 otherwise. A side change with t outside [0, 1] or a person shorter
// than min_height_mm updates the side without counting.
int line_side_update(const LineGeom& g, std::int8_t& side, const double x_mm[3], std::int32_t height_mm);

// An occupancy zone: axis-aligned box in the camera frame (min <= x <= max per axis).
struct ZoneBox {
  double min[3] = {}, max[3] = {};
};
// The same rounding as line_side_update.
bool zone_contains(const ZoneBox& z, const double x_mm[3]);

}  // namespace hc::drivers::sim
