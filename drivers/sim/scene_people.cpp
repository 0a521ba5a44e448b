// drivers/sim/scene_people.cpp — people: arrivals, groups, routes, dwelling, U-turns; lines and zones per frame.
#include <cmath>
#include <cstring>

#include "sim/scene.hpp"

namespace hc::drivers::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Route {
  int n;
  double pts[6][2];
  double spread_mm;  // lateral offsets are uniform in [-spread, +spread]
  // Where the floor narrows (ground_long beside the ramp: the ramp's front face is a wall), people
  // close up sideways into [x_lo, x_hi] over 2 m before y_from, keeping their order; 0 = no narrowing.
  double narrow_from_y_mm = 0, narrow_x_lo_mm = 0, narrow_x_hi_mm = 0;
};

// World-frame routes (scenario.hpp); each starts and ends outside the view.
constexpr Route kRoutes[4] = {
    {2, {{2200, -1500}, {2200, 17900}}, 2600, kRampY0, kRampX1 + 300, kRightWallX - 300},          // ground_long
    {3, {{6400, 8000}, {3000, 8000}, {3000, -1500}}, 700},                                          // ground_cross
    {2, {{-3200, -1500}, {-3200, 17900}}, 1100},                                                    // gallery
    {6, {{4600, -1500}, {4600, 13000}, {2800, 16500}, {-1500, 16500}, {-3600, 14500}, {-3600, -1500}}, 350},  // ramp
};
constexpr double kCornerBlendMm = 1200;  // lateral offsets are blended over this distance at corners

double seg_len(const Route& r, int i) {
  const double dx = r.pts[i + 1][0] - r.pts[i][0], dy = r.pts[i + 1][1] - r.pts[i][1];
  return std::sqrt(dx * dx + dy * dy);
}

double route_len(const Route& r) {
  double L = 0;
  for (int i = 0; i + 1 < r.n; ++i) L += seg_len(r, i);
  return L;
}

// Point at arc length s plus a lateral offset along the (corner-blended) left normal; tangent out.
void route_point(const Route& r, double s, double lateral, double& x, double& y, double& tx, double& ty) {
  double acc = 0;
  int i = 0;
  for (; i + 2 < r.n; ++i) {
    const double L = seg_len(r, i);
    if (s <= acc + L) break;
    acc += L;
  }
  const double L = seg_len(r, i);
  const double u = (s - acc) / L;
  tx = (r.pts[i + 1][0] - r.pts[i][0]) / L;
  ty = (r.pts[i + 1][1] - r.pts[i][1]) / L;
  x = r.pts[i][0] + u * (r.pts[i + 1][0] - r.pts[i][0]);
  y = r.pts[i][1] + u * (r.pts[i + 1][1] - r.pts[i][1]);
  double nx = -ty, ny = tx;
  // Blend with the neighbouring segment's normal near a corner so that offsets stay continuous.
  const double to_end = L - (s - acc), from_start = s - acc;
  if (i + 2 < r.n && to_end < kCornerBlendMm) {
    const double L2 = seg_len(r, i + 1);
    const double w = 0.5 * (1.0 - to_end / kCornerBlendMm);
    nx = (1 - w) * nx + w * -(r.pts[i + 2][1] - r.pts[i + 1][1]) / L2;
    ny = (1 - w) * ny + w * (r.pts[i + 2][0] - r.pts[i + 1][0]) / L2;
  } else if (i > 0 && from_start < kCornerBlendMm) {
    const double L0 = seg_len(r, i - 1);
    const double w = 0.5 * (1.0 - from_start / kCornerBlendMm);
    nx = (1 - w) * nx + w * -(r.pts[i][1] - r.pts[i - 1][1]) / L0;
    ny = (1 - w) * ny + w * (r.pts[i][0] - r.pts[i - 1][0]) / L0;
  }
  const double nn = std::sqrt(nx * nx + ny * ny);
  x += lateral * nx / nn;
  y += lateral * ny / nn;
}

constexpr std::uint8_t kClothes[][3] = {
    {190, 172, 148}, {140, 98, 56}, {30, 30, 34},  {200, 40, 40},  {40, 60, 150}, {230, 230, 225},
    {90, 120, 60},   {150, 150, 150}, {92, 76, 76}, {220, 190, 60}, {60, 40, 90},  {180, 110, 150},
};  // includes tile beige, wood brown and the carpet's colour
constexpr std::uint8_t kHair[][3] = {{40, 28, 20}, {90, 60, 30}, {20, 20, 20}, {170, 140, 90}, {120, 120, 120}};

// route_point, then the route's narrowing: a person's X across the route's whole width (the spread
// and the group members' extra 600 mm) is mapped into the narrow passage, blended in over 2 m.
// Without it, ground_long people with X < kRampX1 walked into the ramp's front face at kRampY0 and
// came out on the ramp, up to 3.3 m higher in one frame.
void person_point(const Route& r, double s, double lateral, double& x, double& y, double& tx, double& ty) {
  route_point(r, s, lateral, x, y, tx, ty);
  if (r.narrow_x_hi_mm <= r.narrow_x_lo_mm) return;
  constexpr double kBlendMm = 2000;
  const double w = std::fmin(1.0, std::fmax(0.0, (y - (r.narrow_from_y_mm - kBlendMm)) / kBlendMm));
  if (w <= 0) return;
  const double x_mid = r.pts[0][0], half = r.spread_mm + 600;  // a straight route along Y (ground_long)
  const double x_narrow = r.narrow_x_lo_mm + (x - (x_mid - half)) * (r.narrow_x_hi_mm - r.narrow_x_lo_mm) / (2 * half);
  x += w * (x_narrow - x);
}

}  // namespace

std::uint64_t Scene::rnd() {
  std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Scene::uniform(double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rnd() >> 11) * (1.0 / 9007199254740992.0);
}

int Scene::active_people() const {
  int n = 0;
  for (const auto& p : people_) n += p.active ? 1 : 0;
  return n;
}

double Scene::current_gain() const {
  double g = 1;
  for (const auto& s : sc_.gain_steps)
    if (frame_ >= s.frame) g = s.gain;
  return g * (1.0 + sc_.drift * std::sin(2 * kPi * frame_ / (sim_fps_ * sc_.drift_period_s)));
}

void Scene::spawn_one(int route, int dir, double s_mm, double lateral_mm, double speed_mmps, double height_mm) {
  Person* slot = nullptr;
  for (auto& p : people_)
    if (!p.active) {
      slot = &p;
      break;
    }
  if (slot == nullptr) {  // full: the arrival is dropped and counted
    ++dropped_;
    return;
  }
  Person& p = *slot;
  p = Person{};
  p.active = true;
  p.id = next_id_++;
  p.route = route;
  p.dir = dir;
  p.s_mm = s_mm;
  p.lateral_mm = lateral_mm;
  p.speed_mmps = speed_mmps;
  p.height_mm = height_mm;
  p.width = uniform(0.8, 1.25);
  p.phase = uniform(0, 2 * kPi);
  const double L = route_len(kRoutes[route]);
  if (uniform(0, 1) < sc_.dwell_prob) p.dwell_at_mm = uniform(0.25 * L, 0.75 * L);
  if (uniform(0, 1) < sc_.uturn_prob) {
    // Turn back near a count line when one lies on the route (a U-turn "at the line"), else midway.
    double best = uniform(0.3 * L, 0.7 * L), best_d = 1e30;
    for (int k = 0; k < nlines_; ++k)
      for (double s = 0; s < L; s += 100) {
        double x, y, tx, ty;
        person_point(kRoutes[route], s, lateral_mm, x, y, tx, ty);
        const double w[3] = {x, y, floor_height_mm(x, y) + 0.55 * height_mm};
        double c[3];
        world_to_cam(w, c);
        double r[3] = {c[0] - lines_[k].p0[0], c[1] - lines_[k].p0[1], c[2] - lines_[k].p0[2]};
        const double sd = std::fabs(r[0] * lines_[k].n[0] + r[1] * lines_[k].n[1] + r[2] * lines_[k].n[2]);
        const double t = (r[0] * lines_[k].d[0] + r[1] * lines_[k].d[1] + r[2] * lines_[k].d[2]) / lines_[k].len2;
        if (t >= 0 && t <= 1 && sd < best_d && (dir > 0 ? s > 0.15 * L : s < 0.85 * L)) {
          best_d = sd;
          best = s;
        }
      }
    p.uturn_at_mm = best + dir * uniform(-700, 700);
  }
  const auto& sh = kClothes[rnd() % 12];
  const auto& tr = kClothes[rnd() % 12];
  const auto& hr = kHair[rnd() % 5];
  std::memcpy(p.shirt, sh, 3);
  std::memcpy(p.trousers, tr, 3);
  std::memcpy(p.hair, hr, 3);
  update_derived(p);
  for (int k = 0; k < nlines_; ++k) line_side_update(lines_[k], p.side[k], p.cog_cam, static_cast<std::int32_t>(p.height_mm));
}

void Scene::spawn(bool anywhere) {
  double wsum = 0;
  for (double w : sc_.route_weights) wsum += w;
  double pick = uniform(0, wsum);
  int route = 0;
  while (route < 3 && pick >= sc_.route_weights[route]) pick -= sc_.route_weights[route++];
  const Route& r = kRoutes[route];
  const double L = route_len(r);
  const int dir = uniform(0, 1) < 0.5 ? 1 : -1;
  const double s = anywhere ? uniform(0.05 * L, 0.95 * L) : (dir > 0 ? 1.0 : L - 1.0);
  const double speed = uniform(sc_.speed_min_mps, sc_.speed_max_mps) * 1000.0;
  const double lateral = uniform(-r.spread_mm, r.spread_mm);
  const int size = uniform(0, 1) < sc_.group_prob ? 2 + static_cast<int>(rnd() % 2) : 1;
  for (int k = 0; k < size; ++k) {
    // Group members walk side by side, 550 mm apart, at the same speed.
    double lat = lateral + 550.0 * (k - 0.5 * (size - 1));
    if (lat > r.spread_mm + 600) lat = r.spread_mm + 600;
    if (lat < -r.spread_mm - 600) lat = -r.spread_mm - 600;
    spawn_one(route, dir, s, lat, speed, uniform(sc_.height_min_mm, sc_.height_max_mm));
  }
}

void Scene::update_derived(Person& p) {
  double x, y, tx, ty;
  person_point(kRoutes[p.route], p.s_mm, p.lateral_mm, x, y, tx, ty);
  p.fx = x;
  p.fy = y;
  p.fz = floor_height_mm(x, y);
  p.hx = tx * p.dir;
  p.hy = ty * p.dir;
  const double cog[3] = {x, y, p.fz + 0.55 * p.height_mm}, head[3] = {x, y, p.fz + p.height_mm};
  world_to_cam(cog, p.cog_cam);
  world_to_cam(head, p.head_cam);
}

void Scene::reset() {
  rng_ = seed_;
  next_id_ = 1;
  frame_ = 0;
  dropped_ = 0;
  nevents_ = 0;
  ntruth_ = 0;
  for (auto& p : people_) p.active = false;
  for (int i = 0; i < sc_.initial_people; ++i) spawn(true);
  for (int z = 0; z < nzones_; ++z) {
    zone_occ_[z] = 0;
    for (const auto& p : people_)
      if (p.active && zone_contains(zones_[z], p.cog_cam)) ++zone_occ_[z];
  }
  view_[0].noise_offset = static_cast<std::uint32_t>(rnd());
  view_[1].noise_offset = static_cast<std::uint32_t>(rnd());
}

bool Scene::make_way(Person& p, double new_s) {
  const double R = sc_.personal_space_mm;
  if (R <= 0) return true;
  const Route& r = kRoutes[p.route];
  double nx, ny, tx, ty;
  person_point(r, new_s, p.lateral_mm, nx, ny, tx, ty);
  const double hx = tx * p.dir, hy = ty * p.dir;  // heading
  double push = 0;                                 // sidestep: + to the person's left
  for (const auto& q : people_) {
    if (!q.active || &q == &p || std::fabs(q.fz - p.fz) > 1000) continue;
    const double dx_new = q.fx - nx, dy_new = q.fy - ny, dx_old = q.fx - p.fx, dy_old = q.fy - p.fy;
    const double d_new = std::sqrt(dx_new * dx_new + dy_new * dy_new);
    if (d_new >= 3 * R || d_new >= std::sqrt(dx_old * dx_old + dy_old * dy_old)) continue;  // far, or not closing in
    const bool ahead = dx_old * hx + dy_old * hy > 0;
    const bool standing = q.dwell_frames > 0;
    const double cos_heading = q.hx * hx + q.hy * hy;
    const double left = dx_old * -hy + dy_old * hx;  // > 0: q is on p's left
    if (!standing && cos_heading > 0.5) {
      if (ahead && d_new < 2 * R) return false;  // following: keep two personal spaces behind
    } else if (!standing && cos_heading < -0.5) {
      push += left > 0 ? -1 : 1;  // coming towards each other: both step aside early, within 3 spaces
    } else if (d_new < R) {
      if (!standing && p.id > q.id) return false;  // paths crossing: the later arrival gives way
      push += left > 0 ? -1 : 1;                   // someone standing (or giving way to p): step round
    }
  }
  if (push != 0) {
    // Up to 50 mm per frame sideways; the person's left is the route's left when walking along it
    // (dir +1), its right against it.
    const double step = push > 0 ? 50.0 : -50.0, lim = r.spread_mm + 600;
    p.lateral_mm = std::fmax(-lim, std::fmin(lim, p.lateral_mm + step * p.dir));
  }
  return true;
}

void Scene::step() {
  ++frame_;
  nevents_ = 0;
  const double dt = 1.0 / sim_fps_;
  for (auto& p : people_) {
    if (!p.active) continue;
    if (p.dwell_frames > 0) {
      --p.dwell_frames;
    } else {
      const double before = p.s_mm;
      const double step_mm = p.dir * p.speed_mmps * dt;
      if (make_way(p, p.s_mm + step_mm)) {
        p.s_mm += step_mm;
        p.phase += kPi * p.speed_mmps * dt / 700.0;  // one step every 700 mm
      } else {
        // Behind someone walking the same way (or giving way): the longest of 7/8, 6/8 .. 1/8 of the
        // step that the rule allows, so a follower keeps pace rather than stopping every other
        // frame; none: wait a frame (nothing moved).
        int k = 7;
        while (k > 0 && !make_way(p, p.s_mm + step_mm * k / 8)) --k;
        if (k == 0) continue;
        p.s_mm += step_mm * k / 8;
        p.phase += kPi * p.speed_mmps * dt * k / 8 / 700.0;
      }
      auto passed = [&](double at) { return at >= 0 && ((before < at && p.s_mm >= at) || (before > at && p.s_mm <= at)); };
      if (passed(p.dwell_at_mm)) {
        p.dwell_frames = static_cast<std::int32_t>(uniform(sc_.dwell_min_s, sc_.dwell_max_s) * sim_fps_);
        p.dwell_at_mm = -1;
      }
      if (passed(p.uturn_at_mm)) {
        p.dir = -p.dir;
        p.uturn_at_mm = -1;
      }
      if (p.s_mm < 0 || p.s_mm > route_len(kRoutes[p.route])) {
        p.active = false;
        continue;
      }
    }
    update_derived(p);
    for (int k = 0; k < nlines_; ++k) {
      const int ev = line_side_update(lines_[k], p.side[k], p.cog_cam, static_cast<std::int32_t>(p.height_mm));
      if (ev != 0 && nevents_ < kMaxPeople * kMaxSimLines) events_[nevents_++] = CrossingEvent{p.id, k, ev > 0};
    }
  }
  const double expected = sc_.arrival_per_min / 60.0 * dt;
  int arrivals = static_cast<int>(expected);
  if (uniform(0, 1) < expected - arrivals) ++arrivals;
  for (int i = 0; i < arrivals; ++i) spawn(false);
  for (int z = 0; z < nzones_; ++z) {
    zone_occ_[z] = 0;
    for (const auto& p : people_)
      if (p.active && zone_contains(zones_[z], p.cog_cam)) ++zone_occ_[z];
  }
  view_[0].noise_offset = static_cast<std::uint32_t>(rnd());
  view_[1].noise_offset = static_cast<std::uint32_t>(rnd());
}

}  // namespace hc::drivers::sim
