// firmware/src/tracker.cpp — track table: EKF predict, Mahalanobis gating, optimal assignment, birth and death.
#include "firmware/tracker.hpp"

#include <algorithm>

#include <cmath>

namespace hc::fw {

namespace {
EkfMeas<Q24> to_meas(const Measurement& m) {
  return {Q24::from_fraction(m.u_q4, 4), Q24::from_fraction(m.v_q4, 4), Q24::from_fraction(m.d_q8, 8)};
}
}  // namespace

bool Tracker::init(const TrackParams& p, const StereoGeometry& g, double fps) {
  if (fps <= 0 || g.focal_q8 <= 0 || g.baseline_q8 <= 0) return false;
  if (p.birth_hits < 1 || p.death_misses < 1 || p.tentative_misses < 1 || p.gate_sigma_q8 <= 0 ||
      p.birth_gate_sigma_q8 <= 0)
    return false;
  if (p.meas_sigma_uv_q4 <= 0 || p.meas_sigma_d_q4 <= 0 || p.accel_sigma_mm_s2 <= 0 || p.min_z_mm <= 0) return false;
  p_ = p;
  // Configuration time: floating point to fixed point once.
  const double f = static_cast<double>(g.focal_q8) / 256.0, b = static_cast<double>(g.baseline_q8) / 256.0;
  const double acc = p.accel_sigma_mm_s2 / (fps * fps);  // mm / frame^2
  const double suv = p.meas_sigma_uv_q4 / 16.0, sd = p.meas_sigma_d_q4 / 16.0;
  const double sv0 = p.init_speed_sigma_mm_s / fps;
  model_.f_px = Q24::from_double(f);
  model_.u0_px = Q24::from_double(g.cx_q4 / 16.0);
  model_.v0_px = Q24::from_double(g.cy_q4 / 16.0);
  model_.bf_mmpx = Q24::from_double(b * f);
  model_.q_acc = Q24::from_double(acc * acc);
  model_.r_u = model_.r_v = Q24::from_double(suv * suv);
  model_.r_d = Q24::from_double(sd * sd);
  model_.var_v0 = Q24::from_double(sv0 * sv0);
  model_.min_z_mm = Q24::from_int(p.min_z_mm);
  const double gate = p.gate_sigma_q8 / 256.0;
  gate2_ = Q24::from_double(gate * gate);
  const double birth_gate = p.birth_gate_sigma_q8 / 256.0;
  birth_gate2_ = Q24::from_double(birth_gate * birth_gate);
  reset();
  return true;
}

void Tracker::reset() {
  for (Track& t : tracks_) t = Track{};
  for (Lost& l : lost_) l = Lost{};
}

void Tracker::keep_lost(const Track& t) {
  if (p_.reid_frames <= 0 || !t.confirmed) return;
  int slot = 0;
  for (int i = 0; i < hc::cap::kMaxTracks; ++i) {
    if (lost_[i].id == 0) {
      slot = i;
      break;
    }
    if (lost_[i].age > lost_[slot].age) slot = i;
  }
  lost_[slot].id = t.id;
  lost_[slot].age = 0;
  for (int k = 0; k < 6; ++k) lost_[slot].x[k] = t.ekf.x[k];
}

// The id of the kept track nearest to t's position (within reid_mm of where it would be now), or 0.
std::uint32_t Tracker::take_lost_id(const Track& t) {
  int best = -1;
  std::int64_t best_d2 = std::int64_t{p_.reid_mm} * p_.reid_mm;
  for (int i = 0; i < hc::cap::kMaxTracks; ++i) {
    const Lost& l = lost_[i];
    if (l.id == 0) continue;
    const Q24 age = Q24::from_int(l.age);
    std::int64_t d2 = 0;
    for (int a = 0; a < 6; a += 2) {
      const std::int64_t d = (t.ekf.x[a] - (l.x[a] + l.x[a + 1] * age)).round_int();
      d2 += d * d;
    }
    if (d2 <= best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  if (best < 0) return 0;
  const std::uint32_t id = lost_[best].id;
  lost_[best] = Lost{};
  ++reid_;
  return id;
}

// The row of the coasting confirmed track that the newly confirmed t continues (header), or -1.
int Tracker::coasting_owner(const Track& t) const {
  if (p_.takeover_mm <= 0) return -1;
  const std::int64_t reach2 = std::int64_t{p_.takeover_mm} * p_.takeover_mm;
  int best = -1;
  std::int64_t best_d2 = reach2;
  const Vec3Mm p = t.position_mm();
  for (int i = 0; i < hc::cap::kMaxTracks; ++i) {
    const Track& o = tracks_[i];
    // Measured at or after t's birth (this frame included): two people at once. Wrap-safe.
    if (!o.used || !o.confirmed || static_cast<std::int32_t>(o.updated_frame - t.born_frame) >= 0) continue;
    const std::int64_t d2 = segment_distance2_mm2(p, o.measured_mm, o.position_mm());
    if (d2 <= best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  if (best < 0) return -1;
  // In a crowd the new track may be someone else who came out from behind: no take-over when
  // another confirmed track is as near.
  for (int i = 0; i < hc::cap::kMaxTracks; ++i) {
    const Track& o = tracks_[i];
    if (i == best || !o.used || !o.confirmed) continue;
    const Vec3Mm q = o.position_mm();
    const std::int64_t dx = q.x_mm - p.x_mm, dy = q.y_mm - p.y_mm, dz = q.z_mm - p.z_mm;
    if (dx * dx + dy * dy + dz * dz <= reach2) return -1;
  }
  return best;
}

// Colour term of the assignment cost, in the Mahalanobis cost's units (1/4096 sigma^2): the squared
// colour distance over 3 channels in colour_sigma units, capped at 4 sigma^2 so that a lighting
// change cannot outweigh position.
std::int64_t Tracker::colour_cost(const Track& t, const Measurement& m) const {
  if (p_.colour_sigma <= 0 || !t.has_colour || !m.has_colour) return 0;
  std::int64_t d2_q8 = 0;  // (1/16 level)^2
  for (int k = 0; k < 3; ++k) {
    const std::int64_t d = t.rgb_q4[k] - m.rgb[k] * 16;
    d2_q8 += d * d;
  }
  const std::int64_t s2_q8 = std::int64_t{p_.colour_sigma} * p_.colour_sigma * 256 * 3;
  return std::min<std::int64_t>(4 * 4096, d2_q8 * 4096 / s2_q8);
}

void Tracker::keep_on_floor(Track& t) const {
  const std::int64_t up[3] = {p_.up_q12[0], p_.up_q12[1], p_.up_q12[2]};
  if (up[0] == 0 && up[1] == 0 && up[2] == 0) return;
  // v -= (v . up) up, velocities Q24 mm/frame, up Q12.
  Q24* v[3] = {&t.ekf.x[1], &t.ekf.x[3], &t.ekf.x[5]};
  const std::int64_t dot = (v[0]->raw * up[0] + v[1]->raw * up[1] + v[2]->raw * up[2]) >> 12;
  for (int k = 0; k < 3; ++k) v[k]->raw -= (dot * up[k]) >> 12;
}

// Squared 3D distance, mm^2, of a measurement from a track's (predicted) position.
static std::int64_t dist2_mm(const Track& t, const Measurement& m) {
  const Vec3Mm p = t.position_mm();
  const std::int64_t dx = m.x_mm - p.x_mm, dy = m.y_mm - p.y_mm, dz = m.z_mm - p.z_mm;
  return dx * dx + dy * dy + dz * dz;
}

int Tracker::predictions(TrackPrediction* out, int capacity, int max_misses) const {
  int n = 0;
  for (int i = 0; i < hc::cap::kMaxTracks && n < capacity; ++i) {
    const Track& t = tracks_[i];
    if (!t.used || !t.confirmed || t.misses > max_misses) continue;
    EkfState<Q24> s = t.ekf;
    ekf_predict(model_, s);
    const EkfMeas<Q24> m = ekf_project(model_, s);
    out[n++] = {static_cast<std::int32_t>(m.u.raw >> (Q24::kFracBits - 4)),
                static_cast<std::int32_t>(m.v.raw >> (Q24::kFracBits - 4)),
                static_cast<std::int32_t>(m.d.raw >> (Q24::kFracBits - 8))};
  }
  return n;
}

void Tracker::step(const Measurement* meas, int n_meas) {
  if (n_meas > hc::cap::kMaxMeasurements) n_meas = hc::cap::kMaxMeasurements;
  if (n_meas < 0) n_meas = 0;
  ++frame_;
  for (Lost& l : lost_)
    if (l.id != 0 && ++l.age > p_.reid_frames) l = Lost{};
  // Predict (Eq. (5)/(6)).
  int n_rows = 0;
  for (int i = 0; i < hc::cap::kMaxTracks; ++i) {
    Track& t = tracks_[i];
    t.updated = false;
    if (!t.used) continue;
    ekf_predict(model_, t.ekf);
    row_track_[n_rows++] = i;
  }
  // Gate: cost = squared Mahalanobis distance (Q12) inside the gate; one dummy column per row
  // ("no measurement") at the gate's cost, so that a pair is taken only when it is inside the gate.
  const int n_cols = n_meas + n_rows;
  const std::int64_t miss_cost = gate2_.raw >> 12;
  EkfInnovation<Q24> in;
  for (int r = 0; r < n_rows; ++r) {
    const Track& t = tracks_[row_track_[r]];
    std::int64_t* row = cost_ + static_cast<long>(r) * kCols;
    for (int j = 0; j < n_meas; ++j) {
      ekf_innovate(model_, t.ekf, to_meas(meas[j]), in);
      const Q24 m2 = in.ok ? ekf_mahalanobis2(in) : Q24::from_raw(Q24::kMax);
      const std::int64_t d2 = dist2_mm(t, meas[j]);
      gated_[row_track_[r]][j] = in.ok && m2 <= gate2_ && (p_.gate_mm <= 0 || d2 <= std::int64_t{p_.gate_mm} * p_.gate_mm);
      near_[row_track_[r]][j] = in.ok && m2 <= birth_gate2_;
      row[j] = gated_[row_track_[r]][j] ? (m2.raw >> 12) + colour_cost(t, meas[j]) : kNoAssignCost;
    }
    for (int k = 0; k < n_rows; ++k) row[n_meas + k] = k == r ? miss_cost : kNoAssignCost;
  }
  if (n_rows > 0 && !assign_.solve(cost_, n_rows, n_cols, row_to_col_)) {
    for (int r = 0; r < n_rows; ++r) row_to_col_[r] = -1;
  }
  bool meas_used[hc::cap::kMaxMeasurements] = {};
  for (int r = 0; r < n_rows; ++r) {
    const int c = row_to_col_[r];
    if (c < 0 || c >= n_meas) continue;
    meas_used[c] = true;
  }
  // Update. The paper's occlusion rule: a measurement that is also inside the gate of another
  // confirmed track which found nothing of its own is likely the merged blob of both; neither is
  // updated with it (both are predicted only).
  for (int r = 0; r < n_rows; ++r) {
    const int c = row_to_col_[r];
    if (c < 0 || c >= n_meas) continue;
    const int i = row_track_[r];
    bool unique = true;
    for (int r2 = 0; r2 < n_rows && unique; ++r2) {
      const int k = row_track_[r2];
      if (k == i || !tracks_[k].confirmed || !gated_[k][c]) continue;
      if (row_to_col_[r2] < 0 || row_to_col_[r2] >= n_meas) unique = false;
    }
    if (!unique) {
      ++ambiguous_;
      continue;
    }
    Track& t = tracks_[i];
    ekf_innovate(model_, t.ekf, to_meas(meas[c]), in);
    if (!in.ok) continue;
    ekf_update(t.ekf, in);
    t.updated = true;
    t.updated_frame = frame_;
    t.measured_mm = t.position_mm();
    ++t.hits;
    t.misses = 0;
    if (meas[c].has_colour) {
      for (int k = 0; k < 3; ++k)
        t.rgb_q4[k] = t.has_colour ? (3 * t.rgb_q4[k] + meas[c].rgb[k] * 16) / 4 : meas[c].rgb[k] * 16;
      t.has_colour = true;
    }
    t.height_mm = (3 * t.height_mm + meas[c].height_mm) / 4;
    t.head_mm = {(3 * t.head_mm.x_mm + meas[c].x_mm) / 4, (3 * t.head_mm.y_mm + meas[c].top_y_mm) / 4,
                 (3 * t.head_mm.z_mm + meas[c].z_mm) / 4};
  }
  // Misses, deaths, confirmation.
  for (int r = 0; r < n_rows; ++r) {
    Track& t = tracks_[row_track_[r]];
    if (!t.updated) {
      ++t.misses;
      if (p_.coast_on_floor) keep_on_floor(t);
    }
    const bool bad = t.ekf.P[0][0] <= Q24{} || t.ekf.P[2][2] <= Q24{} || t.ekf.P[4][4] <= Q24{} ||
                     t.ekf.x[4] < model_.min_z_mm || t.ekf.P[4][4].saturated() || t.ekf.x[0].saturated() ||
                     t.ekf.x[2].saturated() || t.ekf.x[4].saturated();
    if (bad) ++bad_cov_;
    if (bad || (t.confirmed && t.misses > p_.death_misses) || (!t.confirmed && t.misses >= p_.tentative_misses)) {
      if (!bad) keep_lost(t);
      t = Track{};
      continue;
    }
    if (!t.confirmed && t.hits >= p_.birth_hits) {
      const int owner = coasting_owner(t);
      if (owner >= 0) {  // the coasting track's person: its row and id go on with this state
        Track& o = tracks_[owner];
        const std::uint32_t id = o.id;
        o = t;
        o.confirmed = true;
        o.id = id;
        t = Track{};
        ++takeover_;
        continue;
      }
      t.confirmed = true;
      const std::uint32_t old = take_lost_id(t);
      t.id = old != 0 ? old : next_id_++;
    }
  }
  // Births: measurements no track claimed and none within a live track's birth gate (a split region,
  // or the merged blob of two people, is not a new person).
  for (int j = 0; j < n_meas; ++j) {
    if (meas_used[j]) continue;
    bool gated_any = false;
    for (int r = 0; r < n_rows && !gated_any; ++r) {
      const int i = row_track_[r];
      gated_any = gated_[i][j] || (near_[i][j] && (tracks_[i].updated || !p_.birth_gate_measured_only));
    }
    if (gated_any) continue;
    int slot = -1;
    for (int i = 0; i < hc::cap::kMaxTracks; ++i)
      if (!tracks_[i].used) {
        slot = i;
        break;
      }
    if (slot < 0) {
      ++table_full_;
      continue;
    }
    Track& t = tracks_[slot];
    t = Track{};
    t.used = true;
    t.hits = 1;
    t.updated = true;
    t.born_frame = frame_;
    t.updated_frame = frame_;
    t.height_mm = meas[j].height_mm;
    t.head_mm = {meas[j].x_mm, meas[j].top_y_mm, meas[j].z_mm};
    t.has_colour = meas[j].has_colour;
    for (int k = 0; k < 3; ++k) t.rgb_q4[k] = meas[j].rgb[k] * 16;
    ekf_init(model_, to_meas(meas[j]), t.ekf);
    t.measured_mm = t.position_mm();
    if (p_.birth_hits <= 1) {
      t.confirmed = true;
      const std::uint32_t old = take_lost_id(t);
      t.id = old != 0 ? old : next_id_++;
    }
  }
}

}  // namespace hc::fw
