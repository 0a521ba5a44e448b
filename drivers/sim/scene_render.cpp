// drivers/sim/scene_render.cpp — per frame: cast shadows, compose the lit background, ray-cast people, truth maps.
#include <cmath>
#include <cstring>

#include "sim/scene.hpp"

namespace hc::drivers::sim {
namespace {

struct Part {
  double c[3];  // centre, world
  double a;     // horizontal semi-axis, mm
  double k;     // a / vertical semi-axis (the ellipsoid is a sphere after scaling z by k)
  int kind;     // 0 head, 1 torso, 2 leg
};

inline std::uint8_t clamp8(int v) { return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v)); }

int body_parts(const Person& p, Part out[4]) {
  const double H = p.height_mm, w = p.width;
  const double px = -p.hy, py = p.hx;  // left of the heading
  const bool walking = p.dwell_frames == 0;
  const double swing = walking ? 0.10 * H * std::sin(p.phase) : 0.0;
  // Head 0.86H..H, torso 0.46H..0.86H (overlapping the head a little: no neck gap), legs 0..0.5H.
  const double rh = 0.07 * H;
  out[0] = Part{{p.fx, p.fy, p.fz + H - rh}, rh, 1.0, 0};
  out[1] = Part{{p.fx, p.fy, p.fz + 0.665 * H}, 0.105 * H * w, 0.105 * w / 0.205, 1};
  for (int s = 0; s < 2; ++s) {
    const double side = s == 0 ? 1.0 : -1.0;
    const double fwd = side * swing;
    out[2 + s] = Part{{p.fx + side * 0.05 * H * w * px + fwd * p.hx, p.fy + side * 0.05 * H * w * py + fwd * p.hy,
                       p.fz + 0.25 * H},
                      0.048 * H * w,
                      0.048 * w / 0.26,
                      2};
  }
  return 4;
}

}  // namespace

void Scene::shadow_person(View& v, const Person& p) {
  // The body's shadow on its own floor: a capsule from the foot point along the sun's horizontal
  // direction, length H / tan(elevation), radius of the torso, soft edge of shadow_softness_mm.
  if (sun_[2] < 0.05 || sc_.shadow_strength <= 0) return;
  const double H = p.height_mm;
  const double ax = p.fx, ay = p.fy;
  const double bx = p.fx - 0.92 * H * sun_[0] / sun_[2], by = p.fy - 0.92 * H * sun_[1] / sun_[2];
  const double r = 0.1 * H * p.width, soft = sc_.shadow_softness_mm;
  const double ext = r + soft;
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  const double origin_x = v.origin[0] - cam_[0];
  for (int c = 0; c < 4; ++c) {
    const double w[3] = {((c & 1) ? std::fmax(ax, bx) + ext : std::fmin(ax, bx) - ext),
                         ((c & 2) ? std::fmax(ay, by) + ext : std::fmin(ay, by) - ext), p.fz};
    double u, vv, z;
    if (!project(w, origin_x, u, vv, z)) return;
    u0 = std::fmin(u0, u);
    v0 = std::fmin(v0, vv);
    u1 = std::fmax(u1, u);
    v1 = std::fmax(v1, vv);
  }
  const int x0 = std::max(0, static_cast<int>(u0) - 2), x1 = std::min(w_ - 1, static_cast<int>(u1) + 2);
  const int y0 = std::max(0, static_cast<int>(v0) - 2), y1 = std::min(h_ - 1, static_cast<int>(v1) + 2);
  const double sx = bx - ax, sy = by - ay, sl2 = sx * sx + sy * sy + 1e-9;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
      const std::uint8_t kind = v.surf[i];
      if (kind < 1 || kind > 3) continue;
      const std::int32_t* wp = &v.wpos[3 * i];
      if (std::fabs(wp[2] - p.fz) > 1500) continue;  // the other floor
      const double qx = wp[0] - ax, qy = wp[1] - ay;
      double t = (qx * sx + qy * sy) / sl2;
      t = t < 0 ? 0 : (t > 1 ? 1 : t);
      const double dx = qx - t * sx, dy = qy - t * sy;
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d >= ext) continue;
      const double cover = d <= r - soft ? 1.0 : (ext - d) / (2 * soft);
      const int val = static_cast<int>(cover * 255.0 + 0.5);
      if (val > v.shadow[i]) v.shadow[i] = static_cast<std::uint8_t>(val > 255 ? 255 : val);
    }
}

void Scene::draw_person(View& v, int slot, hal::ImageBuffer& out, bool is_left, std::uint32_t gain_q8) {
  const Person& p = people_[slot];
  Part parts[4];
  const int np = body_parts(p, parts);
  const double H = p.height_mm, R = 0.25 * H * p.width + 50;
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  const double origin_x = v.origin[0] - cam_[0];
  for (int c = 0; c < 8; ++c) {
    const double w[3] = {p.fx + ((c & 1) ? R : -R), p.fy + ((c & 2) ? R : -R), p.fz + ((c & 4) ? H : 0.0)};
    double u, vv, z;
    if (!project(w, origin_x, u, vv, z)) return;
    u0 = std::fmin(u0, u);
    v0 = std::fmin(v0, vv);
    u1 = std::fmax(u1, u);
    v1 = std::fmax(v1, vv);
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(u0))), x1 = std::min(w_ - 1, static_cast<int>(std::ceil(u1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(v0))), y1 = std::min(h_ - 1, static_cast<int>(std::ceil(v1)));
  if (is_left) {
    pbox_[slot][0] = x0;
    pbox_[slot][1] = y0;
    pbox_[slot][2] = x1;
    pbox_[slot][3] = y1;
  }
  if (x0 > x1 || y0 > y1) return;
  const std::uint32_t bpp = hal::bytes_per_pixel(out.format);
  const double* o = v.origin;
  // Nearest body part along ray d: its distance (or < 0 for none) and its linear colour.
  const auto hit_person = [&](const double d[3], double limit, double lin[3]) -> double {
    double best = 1e30;
    int bk = -1;
    for (int k = 0; k < np; ++k) {
      const Part& pt = parts[k];
      const double q[3] = {o[0] - pt.c[0], o[1] - pt.c[1], (o[2] - pt.c[2]) * pt.k};
      const double dz = d[2] * pt.k;
      const double A = d[0] * d[0] + d[1] * d[1] + dz * dz;
      const double B = q[0] * d[0] + q[1] * d[1] + q[2] * dz;
      const double C = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - pt.a * pt.a;
      const double disc = B * B - A * C;
      if (disc <= 0) continue;
      const double t = (-B - std::sqrt(disc)) / A;
      if (t > 1 && t < best) {
        best = t;
        bk = k;
      }
    }
    if (bk < 0 || best >= limit) return -1;
    const Part& pt = parts[bk];
    const double hit[3] = {o[0] + best * d[0], o[1] + best * d[1], o[2] + best * d[2]};
    double nrm[3] = {hit[0] - pt.c[0], hit[1] - pt.c[1], (hit[2] - pt.c[2]) * pt.k * pt.k};
    const double nl = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]) + 1e-9;
    double cosi = (nrm[0] * sun_[0] + nrm[1] * sun_[1] + nrm[2] * sun_[2]) / nl;
    if (cosi < 0) cosi = 0;
    const std::uint8_t* base;
    static constexpr std::uint8_t kSkin[3] = {205, 160, 130};
    if (pt.kind == 0)
      base = hit[2] > pt.c[2] - 0.2 * pt.a || nrm[0] * p.hx + nrm[1] * p.hy < 0 ? p.hair : kSkin;
    else
      base = pt.kind == 1 ? p.shirt : p.trousers;
    // Fabric texture: bands 45 mm high and 40 mm patches around the body, so stereo can match.
    const int band = static_cast<int>(std::floor(hit[2] / 45.0));
    const int patch = static_cast<int>(std::floor((hit[0] - pt.c[0] + hit[1] - pt.c[1]) / 40.0));
    const std::uint32_t hsh = static_cast<std::uint32_t>(band) * 73856093u ^ static_cast<std::uint32_t>(patch) * 19349663u ^
                              static_cast<std::uint32_t>(p.id) * 83492791u;
    const double tex = 0.85 + 0.3 * static_cast<double>((hsh >> 7) & 0xFF) / 255.0;
    for (int c = 0; c < 3; ++c) lin[c] = base[c] * tex * (amb_[c] + sunc_[c] * cosi);
    return best;
  };
  const double sub_off = 1.01 * std::sqrt(0.25 * 0.25 + 0.25 * 0.25) / info_.focal_px;  // |delta|, with a margin
  for (int y = y0; y <= y1; ++y) {
    std::uint8_t* row = out.data + static_cast<std::size_t>(y) * out.stride_bytes;
    for (int x = x0; x <= x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
      const double d[3] = {dir_[3 * i], dir_[3 * i + 1], dir_[3 * i + 2]};
      const double limit = std::fmin(static_cast<double>(v.depth[i]), static_cast<double>(v.pdepth[i]));
      // Most of the box is not the person: skip a pixel whose rays provably all miss. A sub-pixel ray
      // is d + delta with |delta| = sub_off; at depth t <= limit its point is within t |delta| of the
      // centre ray's (times max(1, k) after scaling z by k), so when the centre ray passes every
      // part farther than its radius plus limit |delta| (+1 mm), none of the five rays hits.
      bool near = false;
      for (int k = 0; k < np && !near; ++k) {
        const Part& pt = parts[k];
        const double q[3] = {o[0] - pt.c[0], o[1] - pt.c[1], (o[2] - pt.c[2]) * pt.k};
        const double dz = d[2] * pt.k;
        const double A = d[0] * d[0] + d[1] * d[1] + dz * dz;
        const double B = q[0] * d[0] + q[1] * d[1] + q[2] * dz;
        const double miss2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - B * B / A;  // squared distance of closest approach
        const double m = pt.a + limit * sub_off * (pt.k > 1 ? pt.k : 1.0) + 1.0;
        near = miss2 <= m * m;
      }
      if (!near) continue;
      // The pixel integrates 2x2 sub-pixel rays: at the silhouette it mixes person and what is
      // behind (already in `out`). Truth (depth, owner) follows the pixel centre's ray.
      double sum[3] = {0, 0, 0};
      int hits = 0;
      for (const double oy : {-0.25, 0.25})
        for (const double ox : {-0.25, 0.25}) {
          double ds[3], lin[3];
          for (int k = 0; k < 3; ++k) ds[k] = d[k] + (ox * ax_[k] + oy * ay_[k]) / info_.focal_px;
          if (hit_person(ds, limit, lin) < 0) continue;
          ++hits;
          for (int c = 0; c < 3; ++c) sum[c] += lin[c];
        }
      double centre_lin[3];
      const double best = hit_person(d, limit, centre_lin);
      if (hits == 0 && best < 0) continue;
      std::uint8_t* px = row + static_cast<std::size_t>(x) * bpp;
      if (hits > 0) {
        int rgb[3];
        for (int c = 0; c < 3; ++c) {
          const double lin = sum[c] / hits;
          const int vq = static_cast<int>(lin + 0.5);
          rgb[c] = static_cast<int>((static_cast<std::uint32_t>(vq > 255 ? 255 : vq) * gain_q8) >> 8) +
                   noise_[(3 * i + static_cast<std::size_t>(c) + v.noise_offset) & 0xFFFF];
        }
        const int behind_w = 4 - hits;  // sub-samples that see past the person
        if (bpp == 3) {
          for (int c = 0; c < 3; ++c) px[c] = clamp8((rgb[c] * hits + px[c] * behind_w + 2) / 4);
        } else {
          const int g = (77 * rgb[0] + 150 * rgb[1] + 29 * rgb[2] + 128) >> 8;
          px[0] = clamp8((g * hits + px[0] * behind_w + 2) / 4);
        }
      }
      if (best < 0) continue;
      v.pdepth[i] = static_cast<std::uint16_t>(best > 65534 ? 65534 : std::lround(best));
      v.owner[i] = static_cast<std::uint8_t>(slot + 1);
    }
  }
}

void Scene::render_view(View& v, hal::ImageBuffer& out, bool is_left) {
  const std::size_t n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
  std::memset(v.shadow.get(), 0, n);
  for (const auto& p : people_)
    if (p.active) shadow_person(v, p);
  const double g = current_gain();
  const std::uint32_t gain_q8 = static_cast<std::uint32_t>(g * 256.0 + 0.5);
  const std::uint32_t bpp = hal::bytes_per_pixel(out.format);
  const std::int8_t* noise = noise_.get();
  const std::uint32_t off = v.noise_offset;
  for (int y = 0; y < h_; ++y) {
    std::uint8_t* row = out.data + static_cast<std::size_t>(y) * out.stride_bytes;
    const std::size_t i0 = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_);
    for (int x = 0; x < w_; ++x) {
      const std::size_t i = i0 + static_cast<std::size_t>(x);
      const std::uint32_t s = v.shadow[i];
      int c3[3];
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t lit = v.lit[3 * i + c], sh = v.shad[3 * i + c];
        const std::uint32_t val = lit - (((lit - sh) * s + 127) >> 8);  // lit >= sh always
        c3[c] = static_cast<int>((val * gain_q8) >> 8) + noise[(3 * i + static_cast<std::size_t>(c) + off) & 0xFFFF];
      }
      std::uint8_t* px = row + static_cast<std::size_t>(x) * bpp;
      if (bpp == 3) {
        px[0] = clamp8(c3[0]);
        px[1] = clamp8(c3[1]);
        px[2] = clamp8(c3[2]);
      } else {
        px[0] = clamp8((77 * c3[0] + 150 * c3[1] + 29 * c3[2] + 128) >> 8);
      }
    }
  }
  std::memset(v.pdepth.get(), 0xFF, n * sizeof(std::uint16_t));
  std::memset(v.owner.get(), 0, n);
  for (int slot = 0; slot < kMaxPeople; ++slot)
    if (people_[slot].active) draw_person(v, slot, out, is_left, gain_q8);
  out.width = static_cast<std::uint16_t>(w_);
  out.height = static_cast<std::uint16_t>(h_);
}

void Scene::render(hal::ImageBuffer& left, hal::ImageBuffer& right) {
  render_view(view_[0], left, true);
  render_view(view_[1], right, false);
  if (!truth_) return;
  const View& v = view_[0];
  const std::size_t n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t o = v.owner[i];
    if (o != 0) {
      tdisp_[i] = static_cast<std::uint16_t>(std::lround(fb16_ / v.pdepth[i]));
      tlabel_[i] = kLabelMoving;
      tids_[i] = static_cast<std::uint16_t>(people_[o - 1].id);
    } else {
      tdisp_[i] = bgdisp_[i];
      tlabel_[i] = v.shadow[i] >= kShadowLabelMin ? kLabelShadow : kLabelStatic;
      tids_[i] = 0;
    }
  }
  ntruth_ = 0;
  for (int slot = 0; slot < kMaxPeople; ++slot) {
    const Person& p = people_[slot];
    if (!p.active) continue;
    PersonTruth& t = ptruth_[ntruth_++];
    t = PersonTruth{};
    t.id = p.id;
    t.height_mm = static_cast<std::int32_t>(std::lround(p.height_mm));
    for (int k = 0; k < 3; ++k) {
      t.cog_mm[k] = p.cog_cam[k];
      t.head_mm[k] = p.head_cam[k];
    }
    t.u = info_.cx_px + info_.focal_px * p.cog_cam[0] / p.cog_cam[2];
    t.v = info_.cy_px + info_.focal_px * p.cog_cam[1] / p.cog_cam[2];
    int bx0 = w_, by0 = h_, bx1 = -1, by1 = -1;
    for (int y = pbox_[slot][1]; y <= pbox_[slot][3]; ++y)
      for (int x = pbox_[slot][0]; x <= pbox_[slot][2]; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
        if (v.owner[i] != slot + 1) continue;
        ++t.visible_px;
        bx0 = std::min(bx0, x);
        by0 = std::min(by0, y);
        bx1 = std::max(bx1, x);
        by1 = std::max(by1, y);
      }
    if (t.visible_px > 0) {
      t.bbox_x = bx0;
      t.bbox_y = by0;
      t.bbox_w = bx1 - bx0 + 1;
      t.bbox_h = by1 - by0 + 1;
    }
  }
}

}  // namespace hc::drivers::sim
