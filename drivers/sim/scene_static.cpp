// drivers/sim/scene_static.cpp — init time: the atrium's surfaces, textures and light, ray-cast once per pixel.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "sim/scene.hpp"

namespace hc::drivers::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

double hash01(std::int64_t a, std::int64_t b, std::int64_t c) {
  std::uint64_t h = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4Full ^
                    static_cast<std::uint64_t>(c) * 0x165667B19E3779F9ull;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

std::int64_t cell(double v_mm, double size_mm) { return static_cast<std::int64_t>(std::floor(v_mm / size_mm)); }

enum Surf : std::uint8_t { kNone = 0, kGround = 1, kGallery = 2, kRamp = 3, kWall = 4 };

struct Hit {
  double t = 1e30;
  Surf kind = kNone;
  double n[3] = {0, 0, 1};
  int material = 0;  // 0 floor tiles, 1 wood, 2 ramp, 3 concrete, 4 paint, 5 metal
};

// Fraction of the interval [a - e/2, a + e/2] covered by lines of `width` repeating every `period`
// (box filter of the pixel footprint e, so thin lines do not alias into whole dark rows).
double line_cover(double a, double e, double period, double width) {
  if (e < 1e-3) return a - period * std::floor(a / period) < width ? 1.0 : 0.0;
  auto G = [&](double x) {
    const double k = std::floor(x / period);
    return k * width + std::fmin(x - k * period, width);
  };
  const double c = (G(a + 0.5 * e) - G(a - 0.5 * e)) / e;
  return c < 0 ? 0 : (c > 1 ? 1 : c);
}

// Albedo (0..1) of a surface point; ex_mm, ey_mm: the pixel footprint along world X and Y.
void albedo(int material, const double p[3], double ex_mm, double ey_mm, double rgb[3]) {
  const double x = p[0], y = p[1], z = p[2];
  double base[3] = {0.6, 0.6, 0.6};
  double var = 0;
  switch (material) {
    case 0: {  // ground: 600 mm tiles, grout, speckle; a plain low-texture carpet
      if (x > 3500 && x < 5500 && y > 4000 && y < 8000) {
        base[0] = 0.36;
        base[1] = 0.30;
        base[2] = 0.30;
        var = 0.01 * (hash01(cell(x, 200), cell(y, 200), 9) - 0.5);
        break;
      }
      const double cx = line_cover(x, ex_mm, 600, 12), cy = line_cover(y, ey_mm, 600, 12);
      const double grout = 1.0 - (1.0 - cx) * (1.0 - cy);
      const double tone = 0.12 * (hash01(cell(x, 600), cell(y, 600), 1) - 0.5);
      var = 0.16 * (hash01(cell(x, 25), cell(y, 25), 2) - 0.5);
      base[0] = (1 - grout) * (0.74 + tone + var) + grout * 0.30 - var;
      base[1] = (1 - grout) * (0.68 + tone + var) + grout * 0.30 - var;
      base[2] = (1 - grout) * (0.58 + tone + var) + grout * 0.30 - var;
      break;
    }
    case 1: {  // gallery: wood planks along Y
      const std::int64_t plank = cell(x, 150);
      const double tone = 0.14 * (hash01(plank, 0, 3) - 0.5);
      base[0] = 0.55 + tone;
      base[1] = 0.38 + tone * 0.8;
      base[2] = 0.22 + tone * 0.5;
      var = 0.18 * (hash01(plank, cell(y + 300 * static_cast<double>(plank), 40), 4) - 0.5);
      var -= 0.15 * line_cover(x, ex_mm, 150, 8);
      break;
    }
    case 2: {  // ramp: concrete with step nosings every 250 mm
      base[0] = base[1] = base[2] = 0.55;
      var = 0.2 * (hash01(cell(x, 30), cell(y, 30), 5) - 0.5);
      var -= 0.25 * line_cover(x, ex_mm, 250, 30);
      break;
    }
    case 3: {  // concrete walls with signage and doors
      base[0] = 0.62;
      base[1] = 0.62;
      base[2] = 0.60;
      var = 0.22 * (hash01(cell(x + y, 40), cell(z, 40), 6) - 0.5);
      const bool far = y > kFarWallY - 1;
      if (far && x > 0 && x < 4500 && z < 2300) {  // doorway
        base[0] = base[1] = base[2] = 0.12;
        var = 0.03 * (hash01(cell(x, 100), cell(z, 100), 7) - 0.5);
      }
      if (far && x > -600 && x < 5000 && z > 3000 && z < 3900) {  // sign: blue board, white letters
        base[0] = 0.1;
        base[1] = 0.25;
        base[2] = 0.7;
        var = 0;
        if (hash01(cell(x, 120), cell(z, 150), 8) > 0.55) base[0] = base[1] = base[2] = 0.92;
      }
      if (!far && x > kRightWallX - 1 && y > 7000 && y < 9000 && z < 2300) {  // side door
        base[0] = 0.35;
        base[1] = 0.2;
        base[2] = 0.1;
        var = 0.05 * (hash01(cell(y, 80), cell(z, 400), 10) - 0.5);
      }
      break;
    }
    case 4:  // painted gallery edge: nearly flat (a low-texture area)
      base[0] = 0.85;
      base[1] = 0.84;
      base[2] = 0.8;
      var = 0.015 * (hash01(cell(y, 300), cell(z, 300), 11) - 0.5);
      break;
    default:  // railing metal
      base[0] = base[1] = base[2] = 0.18;
      break;
  }
  for (int c = 0; c < 3; ++c) {
    const double v = base[c] + var;
    rgb[c] = v < 0.02 ? 0.02 : (v > 1 ? 1 : v);
  }
}

void consider(Hit& best, double t, Surf kind, double nx, double ny, double nz, int material) {
  if (t > 1.0 && t < best.t) {
    best.t = t;
    best.kind = kind;
    best.n[0] = nx;
    best.n[1] = ny;
    best.n[2] = nz;
    best.material = material;
  }
}

// Nearest static surface along O + t D (t = depth along the optical axis, since D has unit camera-z).
Hit trace(const double o[3], const double d[3]) {
  Hit h;
  auto at = [&](double t, int k) { return o[k] + t * d[k]; };
  auto plane = [&](int k, double value) { return std::fabs(d[k]) < 1e-12 ? -1.0 : (value - o[k]) / d[k]; };
  double t = plane(2, 0);  // ground floor
  if (t > 0) {
    const double x = at(t, 0), y = at(t, 1);
    if (x >= kGalleryEdgeX && x <= kRightWallX && y <= kFarWallY && !(y >= kRampY0 && x <= kRampX1))
      consider(h, t, kGround, 0, 0, 1, 0);
  }
  t = plane(2, kGalleryZ);  // gallery floor
  if (t > 0) {
    const double x = at(t, 0), y = at(t, 1);
    if (x >= kLeftWallX && x <= kGalleryEdgeX && y <= kFarWallY) consider(h, t, kGallery, 0, 0, 1, 1);
  }
  const double dd = d[0] + d[2];  // ramp: X + Z = kRampX1 (Z = 0 at X = kRampX1, kGalleryZ at the edge)
  if (std::fabs(dd) > 1e-12) {
    t = (kRampX1 - o[0] - o[2]) / dd;
    const double x = at(t, 0), y = at(t, 1);
    if (t > 0 && x >= kGalleryEdgeX && x <= kRampX1 && y >= kRampY0 && y <= kFarWallY)
      consider(h, t, kRamp, 0.70710678, 0, 0.70710678, 2);
  }
  t = plane(1, kRampY0);  // the ramp's front face
  if (t > 0) {
    const double x = at(t, 0), z = at(t, 2);
    if (x >= kGalleryEdgeX && x <= kRampX1 && z >= 0 && z <= kRampX1 - x) consider(h, t, kWall, 0, -1, 0, 3);
  }
  t = plane(0, kGalleryEdgeX);  // gallery edge face, railing posts and top rail
  if (t > 0) {
    const double y = at(t, 1), z = at(t, 2);
    if (y <= kRampY0) {
      if (z >= 0 && z <= kGalleryZ) consider(h, t, kWall, 1, 0, 0, 4);
      const bool post = y - 1500 * std::floor(y / 1500) < 60;
      if ((z > kRailTopZ - 80 && z <= kRailTopZ) || (post && z > kGalleryZ && z <= kRailTopZ))
        consider(h, t, kWall, 1, 0, 0, 5);
    }
  }
  t = plane(1, kFarWallY);
  if (t > 0) {
    const double x = at(t, 0), z = at(t, 2);
    if (x >= kLeftWallX && x <= kRightWallX && z >= 0 && z <= 12000) consider(h, t, kWall, 0, -1, 0, 3);
  }
  t = plane(0, kRightWallX);
  if (t > 0 && at(t, 2) >= 0 && at(t, 2) <= 12000 && at(t, 1) <= kFarWallY) consider(h, t, kWall, -1, 0, 0, 3);
  t = plane(0, kLeftWallX);
  if (t > 0 && at(t, 2) >= kGalleryZ && at(t, 2) <= 12000 && at(t, 1) <= kFarWallY) consider(h, t, kWall, 1, 0, 0, 3);
  return h;
}

std::uint8_t q8(double v) {
  const double x = v * 255.0 + 0.5;
  return static_cast<std::uint8_t>(x < 0 ? 0 : (x > 255 ? 255 : x));
}

}  // namespace

double floor_height_mm(double x_mm, double y_mm) {
  if (x_mm < kGalleryEdgeX) return kGalleryZ;
  if (y_mm >= kRampY0 && x_mm <= kRampX1) return kRampX1 - x_mm;  // on the ramp (kGalleryZ at the edge)
  return 0;
}

void Scene::world_to_cam(const double w[3], double c[3]) const {
  const double r[3] = {w[0] - cam_[0], w[1] - cam_[1], w[2] - cam_[2]};
  c[0] = r[0] * ax_[0] + r[1] * ax_[1] + r[2] * ax_[2];
  c[1] = r[0] * ay_[0] + r[1] * ay_[1] + r[2] * ay_[2];
  c[2] = r[0] * az_[0] + r[1] * az_[1] + r[2] * az_[2];
}

bool Scene::project(const double w[3], double origin_x_cam, double& u, double& v, double& z) const {
  double c[3];
  world_to_cam(w, c);
  z = c[2];
  if (z < 100) return false;
  u = info_.cx_px + info_.focal_px * (c[0] - origin_x_cam) / z;
  v = info_.cy_px + info_.focal_px * c[1] / z;
  return true;
}

void Scene::build_view(View& v, double origin_x_cam) {
  const std::size_t n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
  v.lit = std::make_unique<std::uint8_t[]>(3 * n);
  v.shad = std::make_unique<std::uint8_t[]>(3 * n);
  v.wpos = std::make_unique<std::int32_t[]>(3 * n);
  v.surf = std::make_unique<std::uint8_t[]>(n);
  v.depth = std::make_unique<std::uint16_t[]>(n);
  v.shadow = std::make_unique<std::uint8_t[]>(n);
  v.pdepth = std::make_unique<std::uint16_t[]>(n);
  v.owner = std::make_unique<std::uint8_t[]>(n);
  for (int k = 0; k < 3; ++k) v.origin[k] = cam_[k] + origin_x_cam * ax_[k];
  // Colour of the surface a ray meets, lit and in full shadow (linear, 0..255 scale).
  const auto shade = [&](const double d[3], const Hit& hit, double lit[3], double shad[3], double p[3]) {
    for (int k = 0; k < 3; ++k) p[k] = v.origin[k] + hit.t * d[k];
    if (hit.kind == kNone) {  // nothing: the bright skylight
      for (int c = 0; c < 3; ++c) lit[c] = shad[c] = 245;
      return;
    }
    // Pixel footprint: where the neighbouring rays (u+1, v) and (u, v+1) meet the same plane.
    double ex = 0, ey = 0;
    const double np = hit.n[0] * (p[0] - v.origin[0]) + hit.n[1] * (p[1] - v.origin[1]) + hit.n[2] * (p[2] - v.origin[2]);
    for (const double* step : {ax_, ay_}) {
      double d2[3];
      for (int k = 0; k < 3; ++k) d2[k] = d[k] + 0.5 * step[k] / info_.focal_px;  // half: 2x2 sub-samples
      const double nd = hit.n[0] * d2[0] + hit.n[1] * d2[1] + hit.n[2] * d2[2];
      if (std::fabs(nd) < 1e-12) continue;
      const double t2 = np / nd;
      ex += 2 * std::fabs(v.origin[0] + t2 * d2[0] - p[0]);
      ey += 2 * std::fabs(v.origin[1] + t2 * d2[1] - p[1]);
    }
    double a[3];
    albedo(hit.material, p, std::fmin(0.5 * ex, 2000.0), std::fmin(0.5 * ey, 2000.0), a);
    double cosi = hit.n[0] * sun_[0] + hit.n[1] * sun_[1] + hit.n[2] * sun_[2];
    if (cosi < 0) cosi = 0;
    for (int c = 0; c < 3; ++c) {
      lit[c] = 255.0 * a[c] * (amb_[c] + sunc_[c] * cosi);
      shad[c] = 255.0 * a[c] * (amb_[c] + sunc_[c] * cosi * (1.0 - sc_.shadow_strength));
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double d[3] = {dir_[3 * i], dir_[3 * i + 1], dir_[3 * i + 2]};
    const Hit hit = trace(v.origin, d);
    // A sensor pixel integrates light over its area: the colour is the mean of 2x2 sub-pixel rays
    // (point samples would alias fine texture and make sub-pixel disparity unobservable). Depth,
    // surface and world position (truth) come from the pixel centre's ray.
    double lit[3] = {0, 0, 0}, shad[3] = {0, 0, 0};
    for (const double oy : {-0.25, 0.25})
      for (const double ox : {-0.25, 0.25}) {
        double ds[3];
        for (int k = 0; k < 3; ++k) ds[k] = d[k] + (ox * ax_[k] + oy * ay_[k]) / info_.focal_px;
        double l[3], sh[3], ps[3];
        shade(ds, trace(v.origin, ds), l, sh, ps);
        for (int c = 0; c < 3; ++c) {
          lit[c] += 0.25 * l[c];
          shad[c] += 0.25 * sh[c];
        }
      }
    double p[3];
    for (int k = 0; k < 3; ++k) p[k] = v.origin[k] + hit.t * d[k];
    for (int c = 0; c < 3; ++c) {
      v.lit[3 * i + c] = q8(lit[c] / 255.0);
      v.shad[3 * i + c] = q8(shad[c] / 255.0);
      v.wpos[3 * i + c] = static_cast<std::int32_t>(std::lround(p[c]));
    }
    if (hit.kind == kNone) {
      v.surf[i] = kNone;
      v.depth[i] = 0xFFFF;
      continue;
    }
    v.surf[i] = hit.kind;
    v.depth[i] = static_cast<std::uint16_t>(hit.t > 65534 ? 65534 : std::lround(hit.t));
  }
}

bool Scene::init(const Scenario& sc, const hal::CameraInfo& info, std::uint64_t seed, std::string& err) {
  sc_ = sc;
  info_ = info;
  w_ = info.width;
  h_ = info.height;
  if (w_ < 16 || h_ < 16 || info.focal_px <= 0 || info.baseline_mm <= 0) {
    err = "sim: image geometry needs width, height >= 16 and focal_px, baseline_mm > 0";
    return false;
  }
  if (info.format != hal::PixelFormat::rgb8 && info.format != hal::PixelFormat::gray8) {
    err = "sim: pixel format must be rgb8 or gray8";
    return false;
  }
  sim_fps_ = info.fps > 0 ? info.fps : 30.0;
  seed_ = seed == 0 ? 1 : seed;
  fb16_ = info.focal_px * info.baseline_mm * 16.0;
  const double tilt = sc.tilt_deg * kPi / 180.0;
  cam_[0] = 0;
  cam_[1] = 0;
  cam_[2] = sc.mount_height_mm;
  ax_[0] = 1;
  ax_[1] = ax_[2] = 0;
  az_[0] = 0;
  az_[1] = std::cos(tilt);
  az_[2] = -std::sin(tilt);
  ay_[0] = 0;
  ay_[1] = -std::sin(tilt);
  ay_[2] = -std::cos(tilt);
  const double el = sc.sun_elevation_deg * kPi / 180.0, az = sc.sun_azimuth_deg * kPi / 180.0;
  sun_[0] = std::cos(el) * std::sin(az);
  sun_[1] = std::cos(el) * std::cos(az);
  sun_[2] = std::sin(el);
  const double sun_rgb[3] = {1.0, 0.95, 0.84}, amb_rgb[3] = {0.86, 0.93, 1.08};  // warm sun, bluish sky
  for (int c = 0; c < 3; ++c) {
    sunc_[c] = sun_rgb[c] * sc.sun_strength;
    amb_[c] = amb_rgb[c] * sc.ambient;
  }
  const std::size_t n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
  dir_ = std::make_unique<float[]>(3 * n);
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x) {
      const double xn = (x - info.cx_px) / info.focal_px, yn = (y - info.cy_px) / info.focal_px;
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
      for (int k = 0; k < 3; ++k) dir_[3 * i + k] = static_cast<float>(xn * ax_[k] + yn * ay_[k] + az_[k]);
    }
  build_view(view_[0], 0);
  build_view(view_[1], info.baseline_mm);
  bgdisp_ = std::make_unique<std::uint16_t[]>(n);
  for (std::size_t i = 0; i < n; ++i)
    bgdisp_[i] = view_[0].depth[i] == 0xFFFF ? 0 : static_cast<std::uint16_t>(std::lround(fb16_ / view_[0].depth[i]));
  tdisp_ = std::make_unique<std::uint16_t[]>(n);
  tids_ = std::make_unique<std::uint16_t[]>(n);
  tlabel_ = std::make_unique<std::uint8_t[]>(n);
  // Sensor noise: a table of approximately Gaussian samples (sum of four uniforms), sigma = sc.noise.
  noise_ = std::make_unique<std::int8_t[]>(65536);
  std::uint64_t r = seed_ * 0x2545F4914F6CDD1Dull + 1;
  for (int i = 0; i < 65536; ++i) {
    double s = 0;
    for (int k = 0; k < 4; ++k) {
      r ^= r << 13;
      r ^= r >> 7;
      r ^= r << 17;
      s += static_cast<double>(r >> 11) * (1.0 / 9007199254740992.0) - 0.5;
    }
    const double v = s * 1.7320508 * sc.noise;  // var of the sum = 4/12, so *sqrt(3) gives unit sigma
    noise_[i] = static_cast<std::int8_t>(std::lround(v < -120 ? -120 : (v > 120 ? 120 : v)));
  }
  // Lines and zones: camera frame, rounded to whole mm as site.conf states them.
  nlines_ = 0;
  for (const auto& l : sc.lines) {
    if (nlines_ >= kMaxSimLines) break;
    const double fz = floor_height_mm(0.5 * (l.from.x_mm + l.to.x_mm), 0.5 * (l.from.y_mm + l.to.y_mm));
    const double dx = l.to.x_mm - l.from.x_mm, dy = l.to.y_mm - l.from.y_mm;
    const double len = std::sqrt(dx * dx + dy * dy);
    const double sgn = l.in_left ? 1.0 : -1.0;  // left of (dx, dy) seen from above is (-dy, dx)
    const double w0[3] = {l.from.x_mm, l.from.y_mm, fz}, w1[3] = {l.to.x_mm, l.to.y_mm, fz};
    const double wi[3] = {0.5 * (w0[0] + w1[0]) - sgn * 1000.0 * dy / len, 0.5 * (w0[1] + w1[1]) + sgn * 1000.0 * dx / len,
                          fz};
    LineGeom& g = lines_[nlines_];
    world_to_cam(w0, g.p0);
    world_to_cam(w1, g.p1);
    world_to_cam(wi, g.in_side);
    for (int k = 0; k < 3; ++k) {
      g.p0[k] = std::round(g.p0[k]);
      g.p1[k] = std::round(g.p1[k]);
      g.in_side[k] = std::round(g.in_side[k]);
    }
    g.hysteresis_mm = l.hysteresis_mm;
    g.min_height_mm = l.min_height_mm;
    if (!prepare_line(g)) {
      err = "sim: line." + l.name + " is degenerate";
      return false;
    }
    std::snprintf(line_names_[nlines_], sizeof line_names_[nlines_], "%s", l.name.c_str());
    ++nlines_;
  }
  nzones_ = 0;
  for (const auto& z : sc.zones) {
    if (nzones_ >= kMaxSimZones) break;
    const double fz = floor_height_mm(0.5 * (z.x0_mm + z.x1_mm), 0.5 * (z.y0_mm + z.y1_mm));
    ZoneBox& b = zones_[nzones_];
    for (int k = 0; k < 3; ++k) {
      b.min[k] = 1e30;
      b.max[k] = -1e30;
    }
    for (int corner = 0; corner < 8; ++corner) {
      const double w[3] = {(corner & 1) ? z.x1_mm : z.x0_mm, (corner & 2) ? z.y1_mm : z.y0_mm,
                           (corner & 4) ? fz + 2200.0 : fz};
      double c[3];
      world_to_cam(w, c);
      for (int k = 0; k < 3; ++k) {
        b.min[k] = std::fmin(b.min[k], std::floor(c[k]));
        b.max[k] = std::fmax(b.max[k], std::ceil(c[k]));
      }
    }
    std::snprintf(zone_names_[nzones_], sizeof zone_names_[nzones_], "%s", z.name.c_str());
    ++nzones_;
  }
  reset();
  return true;
}

std::string Scene::site_conf_text() const {
  std::string s = "# site.conf — count lines and zones of scenario '" + sc_.name +
                  "' in the appliance's keys (camera frame, mm; docs/replay-format.md)\n";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "camera.width = %u\ncamera.height = %u\ncamera.focal_px = %.6f\ncamera.cx = %.6f\ncamera.cy = %.6f\n"
                "camera.baseline_mm = %.6f\ncamera.fps = %.6f\n",
                static_cast<unsigned>(info_.width), static_cast<unsigned>(info_.height), info_.focal_px, info_.cx_px,
                info_.cy_px, info_.baseline_mm, info_.fps);
  s += buf;
  auto v3 = [&](const double* p) {
    std::snprintf(buf, sizeof buf, "%ld,%ld,%ld", std::lround(p[0]), std::lround(p[1]), std::lround(p[2]));
    return std::string(buf);
  };
  for (int i = 0; i < nlines_; ++i) {
    const std::string k = std::string("line.") + line_names_[i];
    s += k + ".p0_mm = " + v3(lines_[i].p0) + "\n";
    s += k + ".p1_mm = " + v3(lines_[i].p1) + "\n";
    s += k + ".in_side_mm = " + v3(lines_[i].in_side) + "\n";
    s += k + ".hysteresis_mm = " + std::to_string(lines_[i].hysteresis_mm) + "\n";
    s += k + ".min_height_mm = " + std::to_string(lines_[i].min_height_mm) + "\n";
  }
  for (int i = 0; i < nzones_; ++i) {
    const std::string k = std::string("zone.") + zone_names_[i];
    s += k + ".min_mm = " + v3(zones_[i].min) + "\n";
    s += k + ".max_mm = " + v3(zones_[i].max) + "\n";
  }
  return s;
}

}  // namespace hc::drivers::sim
