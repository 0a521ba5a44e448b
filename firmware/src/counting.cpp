// firmware/src/counting.cpp — the count-line rule of counting.hpp (hysteresis, U-turns, hand-over on ID switches).
#include "firmware/counting.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace hc::fw {

bool Counter::init(const CountLineDef* lines, int n_lines, const ZoneDef*, int n_zones, int confirm_frames,
                   std::int32_t pickup_speed_q4) {
  if (n_lines < 0 || n_lines > hc::cap::kMaxLines || n_zones < 0 || n_zones > hc::cap::kMaxZones) return false;
  if (confirm_frames < 1 || confirm_frames > 255 || pickup_speed_q4 < 0) return false;
  confirm_frames_ = confirm_frames;
  pickup_speed_q4_ = pickup_speed_q4;
  for (int i = 0; i < n_lines; ++i) {
    const CountLineDef& l = lines[i];
    // Configuration time: double precision geometry, then fixed point.
    const double ex = l.p1.x_mm - l.p0.x_mm, ey = l.p1.y_mm - l.p0.y_mm, ez = l.p1.z_mm - l.p0.z_mm;
    const double len2 = ex * ex + ey * ey + ez * ez;
    if (len2 < 1.0) return false;
    const double wx = l.in_side.x_mm - l.p0.x_mm, wy = l.in_side.y_mm - l.p0.y_mm, wz = l.in_side.z_mm - l.p0.z_mm;
    const double we = (wx * ex + wy * ey + wz * ez) / len2;
    const double nx = wx - we * ex, ny = wy - we * ey, nz = wz - we * ez;
    const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (nn < 1.0) return false;  // in_side on the line: no "in" direction
    Geo& g = geo_[i];
    g.p0 = l.p0;
    g.dx = static_cast<std::int64_t>(ex);
    g.dy = static_cast<std::int64_t>(ey);
    g.dz = static_cast<std::int64_t>(ez);
    g.len2 = g.dx * g.dx + g.dy * g.dy + g.dz * g.dz;
    g.len_mm = std::max<std::int64_t>(1, std::llround(std::sqrt(len2)));
    g.nx_q16 = std::llround(nx / nn * 65536.0);
    g.ny_q16 = std::llround(ny / nn * 65536.0);
    g.nz_q16 = std::llround(nz / nn * 65536.0);
    // Floor plane normal (p1 - p0) x (in_side - p0).
    const double fx = ey * wz - ez * wy, fy = ez * wx - ex * wz, fz = ex * wy - ey * wx;
    const double fn = std::sqrt(fx * fx + fy * fy + fz * fz);
    g.fx_q16 = std::llround(fx / fn * 65536.0);
    g.fy_q16 = std::llround(fy / fn * 65536.0);
    g.fz_q16 = std::llround(fz / fn * 65536.0);
    g.hysteresis_mm = l.hysteresis_mm;
    g.min_height_mm = l.min_height_mm;
  }
  n_lines_ = n_lines;
  reset();
  return true;
}

void Counter::reset() {
  for (Slot& s : slots_) s = Slot{};
  for (Lost& l : lost_) l = Lost{};
  frame_ = 1;
}

void Counter::line_coords(int line, const Vec3Mm& p, std::int64_t& s_mm, bool& within) const {
  const Geo& g = geo_[line];
  const std::int64_t rx = std::int64_t{p.x_mm} - g.p0.x_mm, ry = std::int64_t{p.y_mm} - g.p0.y_mm,
                     rz = std::int64_t{p.z_mm} - g.p0.z_mm;
  const std::int64_t s_q16 = g.nx_q16 * rx + g.ny_q16 * ry + g.nz_q16 * rz;
  s_mm = s_q16 >= 0 ? (s_q16 + 32768) >> 16 : -((-s_q16 + 32768) >> 16);
  const std::int64_t num = rx * g.dx + ry * g.dy + rz * g.dz;
  within = num >= 0 && num <= g.len2;
}

bool Counter::went_across(int line, const Vec3Mm& from, const Vec3Mm& to) const {
  const Geo& g = geo_[line];
  const std::int64_t rx = std::int64_t{to.x_mm} - from.x_mm, ry = std::int64_t{to.y_mm} - from.y_mm,
                     rz = std::int64_t{to.z_mm} - from.z_mm;
  const std::int64_t normal_mm = (g.nx_q16 * rx + g.ny_q16 * ry + g.nz_q16 * rz) >> 16;
  // Within 60 deg of the normal <=> along^2 <= 3 normal^2, along = (r . d) / |d| (mm: the squares of
  // paths up to 100 km fit in 64 bits).
  const std::int64_t along_mm = (rx * g.dx + ry * g.dy + rz * g.dz) / g.len_mm;
  return along_mm * along_mm <= 3 * normal_mm * normal_mm;
}

void Counter::begin_frame() {
  for (Slot& s : slots_) s.seen = false;
}

std::int32_t Counter::height_above_floor(int line, const Vec3Mm& head) const {
  const Geo& g = geo_[line];
  const std::int64_t h_q16 = g.fx_q16 * (std::int64_t{head.x_mm} - g.p0.x_mm) +
                             g.fy_q16 * (std::int64_t{head.y_mm} - g.p0.y_mm) +
                             g.fz_q16 * (std::int64_t{head.z_mm} - g.p0.z_mm);
  return static_cast<std::int32_t>((h_q16 < 0 ? -h_q16 : h_q16) >> 16);
}

int Counter::observe(int slot, std::uint32_t id, const Vec3Mm& pos, const Vec3Mm& head, Crossing* out, int capacity,
                     bool measured, const Vec3Mm* vel_q4) {
  if (slot < 0 || slot >= hc::cap::kMaxTracks || id == 0) return 0;
  Slot& s = slots_[slot];
  if (s.id != id) {  // a new person in this row: fresh sides, or the sides of a track just lost nearby
    s = Slot{};
    s.id = id;
    int best = -1;
    std::int64_t best_d2 = std::int64_t{kHandoverMm} * kHandoverMm;
    for (int i = 0; i < hc::cap::kMaxTracks; ++i) {
      const Lost& l = lost_[i];
      if (l.frame == 0 || frame_ - l.frame > kHandoverFrames) continue;
      // Compare with where the lost person would be now, walking on at their last velocity (in a
      // crowd the nearest lost track is often someone else's).
      const std::int64_t gap = frame_ - l.frame;
      const std::int64_t dx = pos.x_mm - (l.last.x_mm + l.vel.x_mm * gap / 16),
                         dy = pos.y_mm - (l.last.y_mm + l.vel.y_mm * gap / 16),
                         dz = pos.z_mm - (l.last.z_mm + l.vel.z_mm * gap / 16);
      const std::int64_t d2 = dx * dx + dy * dy + dz * dz;
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
    if (best >= 0) {
      for (int k = 0; k < hc::cap::kMaxLines; ++k) s.line[k] = lost_[best].line[k];
      lost_[best] = Lost{};
      ++handovers_;
    } else {
      // Picked up inside a band (confirmed late, near the line): it came from the side it is on, so
      // leaving the band on the other side counts; or, walking across the line, from the side it
      // walks away from.
      for (int li = 0; li < n_lines_; ++li) {
        const Geo& g = geo_[li];
        std::int64_t s_mm = 0;
        bool within = false;
        line_coords(li, pos, s_mm, within);
        if (within && s_mm != 0 && s_mm > -g.hysteresis_mm && s_mm < g.hysteresis_mm) {
          s.line[li].side = s_mm > 0 ? 1 : -1;
          if (pickup_speed_q4_ > 0 && vel_q4 != nullptr) {
            const std::int64_t vn_q4 = (g.nx_q16 * vel_q4->x_mm + g.ny_q16 * vel_q4->y_mm + g.nz_q16 * vel_q4->z_mm) >> 16;
            const std::int64_t va_q4 = (vel_q4->x_mm * g.dx + vel_q4->y_mm * g.dy + vel_q4->z_mm * g.dz) / g.len_mm;
            if (vn_q4 >= pickup_speed_q4_) s.line[li].side = -1;
            else if (vn_q4 <= -pickup_speed_q4_) s.line[li].side = 1;
            // Walking along the line inside the band (over 60 deg from its normal): it may have
            // walked there since it came into view, so where it came from is unknown (side 0, as the
            // truth has it for such a person): the first side it leaves the band on counts nothing.
            else if (std::abs(va_q4) >= pickup_speed_q4_ && va_q4 * va_q4 > 3 * vn_q4 * vn_q4) s.line[li].side = 0;
          }
          s.line[li].picked_up_in_band = true;
          s.line[li].pickup_pos = pos;
        }
      }
    }
  }
  s.seen = true;
  if (s.observed > 0) {  // velocity, mm per frame x 16, smoothed over about 4 frames
    s.vel.x_mm += ((pos.x_mm - s.last.x_mm) * 16 - s.vel.x_mm) / 4;
    s.vel.y_mm += ((pos.y_mm - s.last.y_mm) * 16 - s.vel.y_mm) / 4;
    s.vel.z_mm += ((pos.z_mm - s.last.z_mm) * 16 - s.vel.z_mm) / 4;
  }
  ++s.observed;
  s.last = pos;
  int n = 0;
  for (int li = 0; li < n_lines_; ++li) {
    const Geo& g = geo_[li];
    std::int64_t s_mm = 0;
    bool within = false;
    line_coords(li, pos, s_mm, within);
    LineMemory& m = s.line[li];
    std::int8_t now = m.side;
    if (s_mm >= g.hysteresis_mm) now = 1;
    else if (s_mm <= -g.hysteresis_mm) now = -1;
    if (now != m.side) {
      const std::int8_t before = m.side;
      m.side = now;
      const bool across = !m.picked_up_in_band || went_across(li, m.pickup_pos, pos);
      m.picked_up_in_band = false;
      if (m.pending != 0) {
        m.pending = 0;  // back on the side it came from, unconfirmed: nothing was crossed
        ++pending_dropped_;
        continue;
      }
      if (before == 0 || !within || !across) continue;  // first side seen, passing beside the segment or along the line
      if (g.min_height_mm > 0 && height_above_floor(li, head) < g.min_height_mm) continue;
      if (!measured || confirm_frames_ > 1) {
        m.pending = now;
        m.pending_frame = frame_;
        m.pending_pos = pos;
        m.pending_measured = measured;
        m.beyond = measured ? 1 : 0;
        continue;
      }
      remember(frame_, li, now, pos);
      if (n < capacity) out[n++] = {static_cast<std::uint8_t>(li), now > 0};
    } else if (m.pending != 0 && measured && s_mm * m.pending > 0) {
      // Measured past the line: a crossing made while predicted only is confirmed; one made on a
      // measured frame once it has been beyond the band on confirm_frames measured frames.
      if (m.pending_measured) {
        if (s_mm * m.pending >= g.hysteresis_mm && m.beyond < 255) ++m.beyond;
        if (m.beyond < confirm_frames_) continue;
      }
      remember(m.pending_frame, li, m.pending, m.pending_pos);
      if (n < capacity) out[n++] = {static_cast<std::uint8_t>(li), m.pending > 0};
      m.pending = 0;
    }
  }
  return n;
}

void Counter::remember(std::uint32_t frame, int line, std::int8_t dir, const Vec3Mm& pos) {
  recent_[recent_next_] = {frame, static_cast<std::uint8_t>(line), dir, pos};
  recent_next_ = (recent_next_ + 1) % kRecent;
}

bool Counter::counted_nearby(int line, std::int8_t dir, std::uint32_t frame, const Vec3Mm& pos) const {
  for (const Counted& c : recent_) {
    if (c.frame == 0 || c.line != line || c.dir != dir) continue;
    // Only a crossing made after the pending one: a person ahead in a queue crosses before.
    if (c.frame < frame || c.frame - frame > static_cast<std::uint32_t>(kRecountFrames)) continue;
    const std::int64_t dx = pos.x_mm - c.pos.x_mm, dy = pos.y_mm - c.pos.y_mm, dz = pos.z_mm - c.pos.z_mm;
    if (dx * dx + dy * dy + dz * dz <= std::int64_t{kRecountMm} * kRecountMm) return true;
  }
  return false;
}

int Counter::flush(Crossing* out, std::uint32_t* ids, int capacity) {
  for (Slot& s : slots_) s.seen = false;  // retire every live track into the hand-over table
  int n = end_frame(out, ids, capacity);
  frame_ += kHandoverFrames;  // and let every record fall due
  n += end_frame(out + n, ids ? ids + n : nullptr, capacity - n);
  return n;
}

int Counter::end_frame(Crossing* out, std::uint32_t* ids, int capacity) {
  int n = 0;
  // Pending crossings of lost tracks nobody inherited: counted now, unless already counted by another track.
  for (Lost& l : lost_) {
    if (l.frame == 0 || frame_ - l.frame < static_cast<std::uint32_t>(kHandoverFrames)) continue;
    for (int k = 0; k < n_lines_; ++k) {
      LineMemory& m = l.line[k];
      if (m.pending == 0) continue;
      if (counted_nearby(k, m.pending, m.pending_frame, m.pending_pos)) {
        ++pending_dropped_;
      } else {
        if (n >= capacity) continue;  // no room this frame: stays pending until the next
        remember(m.pending_frame, k, m.pending, m.pending_pos);
        out[n] = {static_cast<std::uint8_t>(k), m.pending > 0};
        if (ids) ids[n] = l.id;
        ++n;
      }
      m.pending = 0;
    }
    if (!l.any_pending()) l = Lost{};
  }
  for (Slot& s : slots_) {
    if (s.id == 0 || s.seen) continue;
    // Retire into the hand-over table. When full, the oldest record without a pending crossing is
    // replaced (one with a pending crossing only if all have one: that crossing is then not counted).
    int slot = -1;
    for (int i = 0; i < hc::cap::kMaxTracks && slot < 0; ++i)
      if (lost_[i].frame == 0) slot = i;
    if (slot < 0) {
      slot = 0;
      for (int i = 1; i < hc::cap::kMaxTracks; ++i) {
        const bool pi = lost_[i].any_pending(), ps = lost_[slot].any_pending();
        if ((ps && !pi) || (ps == pi && lost_[i].frame < lost_[slot].frame)) slot = i;
      }
      for (const LineMemory& m : lost_[slot].line) pending_dropped_ += m.pending != 0;
    }
    Lost& l = lost_[slot];
    l.frame = frame_;
    l.id = s.id;
    l.last = s.last;
    l.vel = s.vel;
    for (int k = 0; k < hc::cap::kMaxLines; ++k) l.line[k] = s.line[k];
    s = Slot{};
  }
  ++frame_;
  return n;
}

}  // namespace hc::fw
