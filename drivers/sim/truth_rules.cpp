// drivers/sim/truth_rules.cpp — the counting rule (plane, signed distance, hysteresis, 0<=t<=1) on true positions.
#include "sim/truth_rules.hpp"

#include <cmath>

namespace hc::drivers::sim {

bool prepare_line(LineGeom& g) {
  double q[3];
  for (int i = 0; i < 3; ++i) {
    g.d[i] = g.p1[i] - g.p0[i];
    q[i] = g.in_side[i] - g.p0[i];
  }
  g.len2 = g.d[0] * g.d[0] + g.d[1] * g.d[1] + g.d[2] * g.d[2];
  if (g.len2 < 1.0) return false;
  // n = component of q perpendicular to d, normalised: lies in the plane and points to in_side.
  const double k = (q[0] * g.d[0] + q[1] * g.d[1] + q[2] * g.d[2]) / g.len2;
  double nn = 0;
  for (int i = 0; i < 3; ++i) {
    g.n[i] = q[i] - k * g.d[i];
    nn += g.n[i] * g.n[i];
  }
  if (nn < 1.0) return false;
  const double inv = 1.0 / std::sqrt(nn);
  for (double& c : g.n) c *= inv;
  return true;
}

int line_side_update(const LineGeom& g, std::int8_t& side, const double x_mm[3], std::int32_t height_mm) {
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = std::round(x_mm[i]) - g.p0[i];
  const double s = r[0] * g.n[0] + r[1] * g.n[1] + r[2] * g.n[2];
  const double t = (r[0] * g.d[0] + r[1] * g.d[1] + r[2] * g.d[2]) / g.len2;
  std::int8_t now = side;
  if (s >= g.hysteresis_mm) now = 1;
  if (s <= -g.hysteresis_mm) now = -1;
  if (now == side) return 0;
  const std::int8_t before = side;
  side = now;
  if (before == 0) return 0;  // the first side is taken without counting
  if (t < 0.0 || t > 1.0) return 0;
  if (g.min_height_mm > 0 && height_mm < g.min_height_mm) return 0;
  return now;
}

bool zone_contains(const ZoneBox& z, const double x_mm[3]) {
  for (int i = 0; i < 3; ++i) {
    const double v = std::round(x_mm[i]);
    if (v < z.min[i] || v > z.max[i]) return false;
  }
  return true;
}

}  // namespace hc::drivers::sim
