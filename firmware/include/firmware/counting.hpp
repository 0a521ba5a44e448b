// firmware/counting.hpp — count lines (3D segments in the camera frame) and occupancy zones.
#pragma once
#include <cstdint>

#include "firmware/capacity.hpp"

namespace hc::fw {

struct Vec3Mm {
  std::int32_t x_mm = 0;  // camera frame of the paper: x right, y down, z along the optical axis
  std::int32_t y_mm = 0;
  std::int32_t z_mm = 0;
};

// Squared distance (mm^2) from p to the segment a-b (a when a == b). Integer; mm up to 10^6.
inline std::int64_t segment_distance2_mm2(const Vec3Mm& p, const Vec3Mm& a, const Vec3Mm& b) {
  const std::int64_t ex = std::int64_t{b.x_mm} - a.x_mm, ey = std::int64_t{b.y_mm} - a.y_mm,
                     ez = std::int64_t{b.z_mm} - a.z_mm;
  const std::int64_t rx = std::int64_t{p.x_mm} - a.x_mm, ry = std::int64_t{p.y_mm} - a.y_mm,
                     rz = std::int64_t{p.z_mm} - a.z_mm;
  const std::int64_t e2 = ex * ex + ey * ey + ez * ez, re = rx * ex + ry * ey + rz * ez;
  const std::int64_t t_q16 = e2 == 0 || re <= 0 ? 0 : re >= e2 ? 65536 : (re << 16) / e2;  // nearest a + t e
  const std::int64_t dx = rx - ((ex * t_q16) >> 16), dy = ry - ((ey * t_q16) >> 16), dz = rz - ((ez * t_q16) >> 16);
  return dx * dx + dy * dy + dz * dz;
}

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
// The counter (not the truth, which sees everyone from their first frame) adds one rule: a track
// first seen inside the band, with no lost track nearby to inherit from, takes the side of the
// line it is on (the sign of s), since it came from there; leaving on the other side counts. When
// it is first seen walking across the line (pickup_speed_q4 of init()), it takes the side it walks
// away from instead.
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

// Crossing detection, exactly the rule above, per (track slot, line). Integer per frame; the line
// geometry is turned into fixed point once in init().
// ID switches: when a confirmed track disappears its last position and sides are kept for
// kHandoverFrames; a new track that appears within kHandoverMm of where it would be by now (its last
// position moved on at its last velocity) inherits those sides instead of
// taking its first side fresh, so a person whose track is replaced while crossing is counted once
// (not zero times, and not twice). The hand-over table holds kMaxTracks records; when full the
// oldest is overwritten.
class Counter {
 public:
  static constexpr int kHandoverFrames = 30;
  static constexpr std::int32_t kHandoverMm = 700;
  static constexpr int kRecountFrames = 30;
  static constexpr std::int32_t kRecountMm = 700;
  struct Crossing {
    std::uint8_t line;
    bool in;  // true: out -> in
  };
  // false when a line is degenerate (p0 == p1, or in_side on the line) or counts exceed capacity.
  // confirm_frames: a crossing made on a measured frame is counted once the track has been measured
  // beyond the band on the new side on this many frames (the crossing frame is the first); meanwhile
  // it is pending as below. 1 = counted at once. Why: a track that overshoots a U-turn made just
  // inside the band (the filter's lag) pokes past it for a frame or two, then comes back.
  // pickup_speed_q4: a track first seen inside a band while walking across the line at least this
  // fast along the line's normal (mm per frame x 16) takes the side it walks away from, not the side
  // it is on: it is crossing (a person first tracked just past the line, e.g. right after the
  // background has learned, is counted). Walking at least this fast along the line (over 60 deg
  // from its normal): no side, since it may have walked inside the band since it came into view
  // (the truth keeps no side for such a person); the first side it leaves the band on counts
  // nothing. Slower (standing, lingering): the side it is on. 0 = off.
  [[nodiscard]] bool init(const CountLineDef* lines, int n_lines, const ZoneDef* zones, int n_zones,
                          int confirm_frames = 1, std::int32_t pickup_speed_q4 = 0);
  void reset();  // forget every track's sides (counts stay with the caller)
  // Call once per frame before observe().
  void begin_frame();
  // A confirmed track in table row `slot` at `pos` (centre of gravity) whose head (top of its region)
  // is at `head`. The height filter takes the person's height as the head's distance from the line's
  // floor plane P (so it needs no camera tilt). Writes up to `capacity` crossings; returns how many.
  // A track first seen inside a line's hysteresis band (confirmed late, near the line) takes the side
  // it is on; leaving the band on the other side counts only if it went there across the line (its
  // path since it was picked up within 60 deg of the line's normal): someone walking along the line
  // inside the band who then steps off it has crossed nothing.
  // `measured`: the track was updated by a measurement this frame (false: predicted only). A crossing
  // made while predicted only is held pending: counted as soon as a measurement (of this track, or of
  // the track that inherits it by hand-over) shows the person on the new side; dropped when the track
  // comes back on the old side; and when the track is lost with nobody inheriting it, counted by
  // end_frame() kHandoverFrames later unless another track crossed the same line in the same direction
  // at most kRecountFrames after it and within kRecountMm of it (then the coasting track ran ahead of
  // the person's own track, as after an ID swap: the person was counted by that one).
  // `vel_q4`: the track's velocity (mm per frame x 16), used only for the pickup rule of init().
  int observe(int slot, std::uint32_t id, const Vec3Mm& pos, const Vec3Mm& head, Crossing* out, int capacity,
              bool measured = true, const Vec3Mm* vel_q4 = nullptr);
  // Height of `head` above line `line`'s floor plane, mm.
  std::int32_t height_above_floor(int line, const Vec3Mm& head) const;
  // Call once per frame after every observe(): rows not observed this frame are retired. Writes the
  // pending crossings of lost tracks that are due (up to `capacity`, the rest wait a frame); returns
  // how many, with the lost track's id in `ids`.
  int end_frame(Crossing* out = nullptr, std::uint32_t* ids = nullptr, int capacity = 0);
  // End of a recording: every pending crossing (of live and of lost tracks) is settled now by the
  // rule of end_frame(), as if its track had just been lost for good. Returns how many are counted.
  int flush(Crossing* out, std::uint32_t* ids, int capacity);
  // Occupancy of zone z given the positions of the confirmed tracks.
  static bool in_zone(const ZoneDef& z, const Vec3Mm& p) {
    return p.x_mm >= z.min.x_mm && p.x_mm <= z.max.x_mm && p.y_mm >= z.min.y_mm && p.y_mm <= z.max.y_mm &&
           p.z_mm >= z.min.z_mm && p.z_mm <= z.max.z_mm;
  }
  // Signed distance s (mm) and whether 0 <= t <= 1, for tests and tools.
  void line_coords(int line, const Vec3Mm& p, std::int64_t& s_mm, bool& within) const;
  int n_lines() const { return n_lines_; }
  std::uint32_t handovers() const { return handovers_; }
  std::uint32_t pending_dropped() const { return pending_dropped_; }  // predicted-only crossings not counted

 private:
  struct Geo {
    Vec3Mm p0;
    std::int64_t dx, dy, dz, len2;       // p1 - p0 and |p1 - p0|^2
    std::int64_t len_mm;                 // |p1 - p0|
    std::int64_t nx_q16, ny_q16, nz_q16;  // unit normal toward in_side, Q16
    std::int64_t fx_q16, fy_q16, fz_q16;  // unit normal of the floor plane P, Q16
    std::int32_t hysteresis_mm, min_height_mm;
  };
  // What is remembered per person and line.
  struct LineMemory {
    std::int8_t side = 0;            // 0 unknown, +1 in, -1 out
    std::int8_t pending = 0;         // crossing not yet confirmed: +1 in, -1 out, 0 none
    bool pending_measured = false;   // made on a measured frame (confirm_frames rule), else while predicted
    std::uint8_t beyond = 0;         // measured frames beyond the band on the new side since it was made
    std::uint32_t pending_frame = 0; // when it was made
    Vec3Mm pending_pos;              // where
    bool picked_up_in_band = false;  // side taken inside the band (confirmed late), not yet seen clear of it
    Vec3Mm pickup_pos;               // where
  };
  struct Slot {
    std::uint32_t id = 0;  // 0 = empty
    bool seen = false;     // observed this frame
    Vec3Mm last;
    Vec3Mm vel;                 // smoothed velocity, mm per frame x 16
    std::int32_t observed = 0;  // frames observed
    LineMemory line[hc::cap::kMaxLines];
  };
  struct Lost {
    std::uint32_t frame = 0;  // frame_ when lost; 0 = empty
    std::uint32_t id = 0;
    Vec3Mm last, vel;
    LineMemory line[hc::cap::kMaxLines];
    bool any_pending() const {
      for (const LineMemory& m : line)
        if (m.pending != 0) return true;
      return false;
    }
  };
  // Crossings counted recently (ring of kRecent; when full the oldest is overwritten), for the
  // duplicate test of pending crossings.
  struct Counted {
    std::uint32_t frame = 0;  // when the line was crossed (a pending crossing: when it was made); 0 = empty
    std::uint8_t line = 0;
    std::int8_t dir = 0;
    Vec3Mm pos;  // where the counting track was then
  };
  static constexpr int kRecent = 2 * hc::cap::kMaxTracks;
  bool went_across(int line, const Vec3Mm& from, const Vec3Mm& to) const;
  void remember(std::uint32_t frame, int line, std::int8_t dir, const Vec3Mm& pos);
  bool counted_nearby(int line, std::int8_t dir, std::uint32_t frame, const Vec3Mm& pos) const;
  Geo geo_[hc::cap::kMaxLines] = {};
  int n_lines_ = 0;
  int confirm_frames_ = 1;
  std::int32_t pickup_speed_q4_ = 0;
  Slot slots_[hc::cap::kMaxTracks];
  Lost lost_[hc::cap::kMaxTracks];
  Counted recent_[kRecent];
  int recent_next_ = 0;
  std::uint32_t frame_ = 1;
  std::uint32_t handovers_ = 0;
  std::uint32_t pending_dropped_ = 0;
};

}  // namespace hc::fw
