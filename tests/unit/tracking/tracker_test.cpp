// tests/unit/tracking/tracker_test.cpp — optimal assignment vs brute force, and the track table's birth, death, occlusion and capacity.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "firmware/assignment.hpp"
#include "firmware/tracker.hpp"

namespace hc::fw {
namespace {

TEST(TrackAssignment, MatchesBruteForceOnRandomMatrices) {
  constexpr int kR = 6, kC = 8;
  Assignment<kR, kC> a;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % kR), m = n + static_cast<int>(rng() % (kC - n + 1));
    std::int64_t cost[kR * kC];
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) cost[i * kC + j] = (rng() % 5 == 0) ? kNoAssignCost : static_cast<std::int64_t>(rng() % 1000);
    int r2c[kR];
    ASSERT_TRUE(a.solve(cost, n, m, r2c));
    std::int64_t got = 0;
    std::vector<bool> taken(m, false);
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(r2c[i], 0);
      ASSERT_FALSE(taken[r2c[i]]);
      taken[r2c[i]] = true;
      got += cost[i * kC + r2c[i]];
    }
    // Brute force over all injective maps rows -> columns.
    std::vector<int> cols(m);
    std::iota(cols.begin(), cols.end(), 0);
    std::int64_t best = INT64_MAX;
    do {
      std::int64_t c = 0;
      for (int i = 0; i < n; ++i) c += cost[i * kC + cols[i]];
      best = std::min(best, c);
    } while (std::next_permutation(cols.begin(), cols.end()));
    EXPECT_EQ(got, best) << "trial " << trial;
  }
}

TEST(TrackAssignment, OptimalWhereGreedyFails) {
  Assignment<2, 2> a;
  // Greedy takes (0,0)=1 first and is left with (1,1)=100: total 101. Optimal: 2 + 3 = 5.
  const std::int64_t cost[4] = {1, 2, 3, 100};
  int r2c[2];
  ASSERT_TRUE(a.solve(cost, 2, 2, r2c));
  EXPECT_EQ(r2c[0], 1);
  EXPECT_EQ(r2c[1], 0);
  EXPECT_FALSE(a.solve(cost, 3, 2, r2c));  // beyond capacity: refused, not overrun
}

constexpr double kF = 400, kB = 120, kCx = 320, kCy = 240;

Measurement meas_at(double x, double y, double z, int height_mm = 1700) {
  Measurement m;
  m.u_q4 = static_cast<std::int32_t>(std::lround((x * kF / z + kCx) * 16));
  m.v_q4 = static_cast<std::int32_t>(std::lround((y * kF / z + kCy) * 16));
  m.d_q8 = static_cast<std::int32_t>(std::lround(kB * kF / z * 256));
  m.x_mm = static_cast<std::int32_t>(x);
  m.y_mm = static_cast<std::int32_t>(y);
  m.z_mm = static_cast<std::int32_t>(z);
  m.height_mm = height_mm;
  return m;
}

std::unique_ptr<Tracker> make_tracker(TrackParams p = {}) {
  auto t = std::make_unique<Tracker>();
  EXPECT_TRUE(t->init(p, StereoGeometry::make(kB, kF, kCx, kCy), 30.0));
  return t;
}

// A lone walker at (x, 500, 6000) mm, measured on `frames` frames, x moving on by step_mm each.
void walk(Tracker& t, double& x, double step_mm, int frames) {
  for (int k = 0; k < frames; ++k, x += step_mm) {
    const Measurement m = meas_at(x, 500, 6000);
    t.step(&m, 1);
  }
}

int confirmed(const Tracker& t) {
  int n = 0;
  for (int i = 0; i < Tracker::capacity(); ++i) n += t.track(i).used && t.track(i).confirmed;
  return n;
}
const Track* find_id(const Tracker& t, std::uint32_t id) {
  for (int i = 0; i < Tracker::capacity(); ++i)
    if (t.track(i).used && t.track(i).id == id) return &t.track(i);
  return nullptr;
}

TEST(TrackTracker, BirthAfterNHitsDeathAfterMMisses) {
  TrackParams p;
  p.birth_hits = 3;
  p.death_misses = 5;
  auto t = make_tracker(p);
  Measurement m = meas_at(0, 0, 4000);
  t->step(&m, 1);
  t->step(&m, 1);
  EXPECT_EQ(confirmed(*t), 0);
  t->step(&m, 1);
  EXPECT_EQ(confirmed(*t), 1);
  const Track* tr = find_id(*t, 1);
  ASSERT_NE(tr, nullptr);
  EXPECT_NEAR(tr->position_mm().z_mm, 4000, 30);
  for (int k = 0; k < 5; ++k) t->step(nullptr, 0);
  EXPECT_EQ(confirmed(*t), 1);  // 5 misses: still alive
  t->step(nullptr, 0);
  EXPECT_EQ(confirmed(*t), 0);  // the 6th miss drops it
  // A single spurious detection never becomes a person.
  t->step(&m, 1);
  t->step(nullptr, 0);
  t->step(nullptr, 0);
  t->step(&m, 1);
  EXPECT_EQ(confirmed(*t), 0);
}

// A walker hidden longer than death_misses comes back where they would be by now: the new track
// takes the old id (within reid_frames and reid_mm); too late, too far or with re-identification
// off, a new id.
std::uint32_t id_after_gap(int reid_frames, int gap_frames, double jump_mm) {
  TrackParams p;
  p.death_misses = 5;
  p.reid_frames = reid_frames;
  auto t = make_tracker(p);
  double x = -1500;
  const double step_mm = 40;  // 1.2 m/s at 30 frames/s
  walk(*t, x, step_mm, 20);
  EXPECT_NE(find_id(*t, 1), nullptr);
  for (int k = 0; k < gap_frames; ++k, x += step_mm) t->step(nullptr, 0);
  EXPECT_EQ(find_id(*t, 1), nullptr);  // given up
  for (int k = 0; k < 3; ++k, x += step_mm) {
    const Measurement m = meas_at(x + jump_mm, 500, 6000);
    t->step(&m, 1);
  }
  EXPECT_EQ(confirmed(*t), 1);
  for (int i = 0; i < Tracker::capacity(); ++i)
    if (t->track(i).used && t->track(i).confirmed) return t->track(i).id;
  return 0;
}

TEST(TrackTracker, AWalkerHiddenLongerThanDeathMissesKeepsTheirId) {
  EXPECT_EQ(id_after_gap(30, 15, 0), 1u);
  EXPECT_EQ(id_after_gap(0, 15, 0), 2u);     // re-identification off
  EXPECT_EQ(id_after_gap(30, 40, 0), 2u);    // hidden too long
  EXPECT_EQ(id_after_gap(30, 15, 1500), 2u); // someone else, 1.5 m away
}

// A walker turns back on the spot (the simulator's U-turn: the velocity flips in one frame). The
// filter's prediction runs on out of the gate, the walker's measurements start a new track behind
// it, and when that one is confirmed it continues the coasting track: the same row and id. With
// take-over off the walker gets a second id. Returns the confirmed ids after the turn.
std::vector<std::uint32_t> ids_after_uturn(int takeover_mm, int* rows_used = nullptr, std::uint32_t* taken = nullptr) {
  TrackParams p;
  p.takeover_mm = takeover_mm;
  p.reid_frames = 0;  // only the take-over may keep the id
  auto t = make_tracker(p);
  double x = -1500;
  const double step_mm = 60;  // 1.8 m/s at 30 frames/s
  walk(*t, x, step_mm, 20);
  int row1 = -1;
  for (int i = 0; i < Tracker::capacity(); ++i)
    if (t->track(i).used && t->track(i).id == 1) row1 = i;
  for (int k = 0; k < 12; ++k) {  // back the way they came
    x -= step_mm;
    const Measurement m = meas_at(x, 500, 6000);
    t->step(&m, 1);
  }
  std::vector<std::uint32_t> ids;
  int used = 0;
  for (int i = 0; i < Tracker::capacity(); ++i) {
    used += t->track(i).used;
    if (t->track(i).used && t->track(i).confirmed) {
      ids.push_back(t->track(i).id);
      if (t->track(i).id == 1) {
        EXPECT_EQ(i, row1) << "the walker's row goes on";
      }
    }
  }
  if (rows_used) *rows_used = used;
  if (taken) *taken = t->taken_over();
  const Track* tr = ids.empty() ? nullptr : find_id(*t, ids.back());
  if (tr) {
    EXPECT_NEAR(tr->position_mm().x_mm, x, 150) << "following the walker back";
  }
  return ids;
}

TEST(TrackTracker, AWalkerWhoTurnsBackOutOfTheGateKeepsTheirTrack) {
  int used = 0;
  std::uint32_t taken = 0;
  EXPECT_EQ(ids_after_uturn(700, &used, &taken), std::vector<std::uint32_t>{1});
  EXPECT_EQ(used, 1) << "the new track's row is freed";
  EXPECT_EQ(taken, 1u);
  const std::vector<std::uint32_t> off = ids_after_uturn(0, nullptr, &taken);
  EXPECT_TRUE(std::find(off.begin(), off.end(), 2u) != off.end()) << "take-over off: a second id";
  EXPECT_EQ(taken, 0u);
}

// The same U-turn under a wide birth gate (30 sigma) and a long death_misses: the walker's
// measurements behind the coasting track fall outside its gate but inside its birth gate. Held off
// only by tracks measured this frame, they start a track that take-over joins to id 1; held off by
// every live track, nobody follows the walker until the coasting track dies. Returns the distance,
// mm, from the walker to the nearest confirmed track after 12 frames back.
double follow_after_uturn_in_birth_gate(bool measured_only) {
  TrackParams p;
  p.birth_gate_sigma_q8 = 30 * 256;
  p.birth_gate_measured_only = measured_only;
  p.takeover_mm = 700;
  p.death_misses = 30;
  auto t = make_tracker(p);
  double x = -1500;
  walk(*t, x, 60, 20);
  for (int k = 0; k < 12; ++k) {
    x -= 60;
    const Measurement m = meas_at(x, 500, 6000);
    t->step(&m, 1);
  }
  double best = 1e9;
  for (int i = 0; i < Tracker::capacity(); ++i) {
    const Track& tr = t->track(i);
    if (!tr.used || !tr.confirmed) continue;
    EXPECT_EQ(tr.id, 1u);
    const Vec3Mm q = tr.position_mm();
    best = std::min(best, std::hypot(q.x_mm - x, q.y_mm - 500.0, q.z_mm - 6000.0));
  }
  return best;
}

TEST(TrackTracker, ATurnInsideTheBirthGateOfACoastingTrackIsFollowed) {
  EXPECT_LT(follow_after_uturn_in_birth_gate(true), 150);
  EXPECT_GT(follow_after_uturn_in_birth_gate(false), 500) << "held off by the coasting track: nobody follows";
}

// Two people: B comes into view 800 mm behind A while A is still measured; then A is hidden. B's
// track was born while A's was measured (two people at once), so it never takes A's id or row.
TEST(TrackTracker, ATrackBornWhileTheOtherWasMeasuredDoesNotTakeItOver) {
  TrackParams p;
  p.takeover_mm = 1200;
  auto t = make_tracker(p);
  double x = -1500;
  walk(*t, x, 40, 20);
  {
    const Measurement m[2] = {meas_at(x, 500, 6000), meas_at(x - 800, 500, 6000)};
    t->step(m, 2);
    x += 40;
  }
  for (int k = 0; k < 4; ++k, x += 40) {  // A hidden, B walks on
    const Measurement m = meas_at(x - 800, 500, 6000);
    t->step(&m, 1);
  }
  EXPECT_EQ(t->taken_over(), 0u);
  ASSERT_NE(find_id(*t, 1), nullptr) << "A coasts on";
  ASSERT_NE(find_id(*t, 2), nullptr) << "B has an id of their own";
}

// Up is camera -y here. A walker whose measured centre also drifts up (the legs being hidden
// behind a counter) coasts, once hidden, along the floor only: x keeps moving, y stops.
TEST(TrackTracker, ATrackPredictedOnlyCoastsAlongTheFloor) {
  for (const bool on : {true, false}) {
    TrackParams p;
    p.coast_on_floor = on;
    p.up_q12[1] = -4096;
    p.death_misses = 20;
    auto t = make_tracker(p);
    double x = -1500, y = 800;
    for (int k = 0; k < 20; ++k, x += 40, y -= 20) {
      const Measurement m = meas_at(x, y, 6000);
      t->step(&m, 1);
    }
    const Track* tr = find_id(*t, 1);
    ASSERT_NE(tr, nullptr);
    const Vec3Mm before = tr->position_mm();
    for (int k = 0; k < 10; ++k) t->step(nullptr, 0);
    tr = find_id(*t, 1);
    ASSERT_NE(tr, nullptr);
    const Vec3Mm after = tr->position_mm();
    EXPECT_NEAR(after.x_mm - before.x_mm, 400, 80) << "on " << on;  // walking on at ~40 mm/frame
    if (on)
      EXPECT_NEAR(after.y_mm - before.y_mm, 0, 30) << "the up-down drift stops after the first predicted frame";
    else
      EXPECT_LT(after.y_mm - before.y_mm, -120) << "off: it goes on rising";
  }
}

// A second measurement just beside a tracked person (a fragment: an arm, a bag, a split region)
// starts no track of its own while within the birth gate; well beyond it, it does.
int tracks_after_fragment(double offset_mm, double birth_gate_sigma) {
  TrackParams p;
  p.birth_gate_sigma_q8 = static_cast<int>(birth_gate_sigma * 256);
  auto t = make_tracker(p);
  double x = -1000;
  for (int k = 0; k < 10; ++k, x += 40) {
    const Measurement m = meas_at(x, 0, 6000);
    t->step(&m, 1);
  }
  for (int k = 0; k < 10; ++k, x += 40) {
    const Measurement m[2] = {meas_at(x, 0, 6000), meas_at(x + offset_mm, 0, 6000)};
    t->step(m, 2);
  }
  return confirmed(*t);
}

TEST(TrackTracker, AFragmentBesideATrackedPersonStartsNoTrack) {
  // 3 sigma gate; at 6 m and f = 400 px, 1 px = 15 mm and sigma_uv = 1.5 px: 250 mm is ~6-7 px away.
  EXPECT_EQ(tracks_after_fragment(250, 3.0), 2) << "gate-only births: the fragment becomes a person";
  EXPECT_EQ(tracks_after_fragment(250, 12.0), 1) << "within the birth gate: no new track";
  EXPECT_EQ(tracks_after_fragment(1500, 12.0), 2) << "1.5 m away: someone else";
}

// A walker is hidden; someone else comes into view 1.8 m from where the hidden one would be by now.
// A Mahalanobis gate wide enough to take them (here 100 sigma: at 6 m 1.8 m is ~80 sigma of the
// centre; a far track's, coasting, grows that wide) makes the
// hidden walker's track jump to them; the metric cap (gate_mm) keeps it coasting and gives the
// newcomer a track of their own. Returns track 1's distance from the newcomer, mm.
double jump_to_newcomer(int gate_mm) {
  TrackParams p;
  p.gate_sigma_q8 = 100 * 256;
  p.birth_gate_sigma_q8 = 6 * 256;
  p.gate_mm = gate_mm;
  auto t = make_tracker(p);
  double x = -1500;
  walk(*t, x, 40, 20);
  for (int k = 0; k < 3; ++k, x += 40) t->step(nullptr, 0);
  const double nx = x + 1800;
  for (int k = 0; k < 4; ++k, x += 40) {
    const Measurement m = meas_at(nx, 500, 6000);
    t->step(&m, 1);
  }
  const Track* tr = find_id(*t, 1);
  EXPECT_NE(tr, nullptr);
  if (!tr) return 0;
  const Vec3Mm q = tr->position_mm();
  return std::hypot(q.x_mm - nx, q.y_mm - 500.0, q.z_mm - 6000.0);
}

TEST(TrackTracker, AHiddenWalkersTrackDoesNotJumpToSomeoneFarOff) {
  EXPECT_LT(jump_to_newcomer(0), 400) << "no cap: the wide gate takes the newcomer";
  EXPECT_GT(jump_to_newcomer(1500), 1200) << "capped at 1.5 m: track 1 coasts on";
}

// Two people walk toward each other and pass; during the pass the labeling sees one merged blob
// for a few frames (or nothing). IDs must stay with the people.
TEST(TrackTracker, IdsStableThroughCrossingAndOcclusion) {
  auto t = make_tracker();
  const double v = 40;  // mm per frame = 1.2 m/s
  std::uint32_t id_a = 0, id_b = 0;
  for (int k = 0; k < 120; ++k) {
    const double xa = -2400 + v * k, xb = 2400 - v * k;
    Measurement m[2];
    int n = 0;
    const bool merged = std::fabs(xa - xb) < 400;
    if (merged) {
      m[n++] = meas_at((xa + xb) / 2, 0, 4300);  // one blob for both
    } else {
      m[n++] = meas_at(xa, 0, 4000);
      m[n++] = meas_at(xb, 0, 4600);
    }
    if (k >= 58 && k <= 61) n = 0;  // full occlusion for 4 frames
    t->step(m, n);
    if (k == 10) {
      for (int i = 0; i < Tracker::capacity(); ++i) {
        const Track& tr = t->track(i);
        if (!tr.used || !tr.confirmed) continue;
        (tr.position_mm().x_mm < 0 ? id_a : id_b) = tr.id;
      }
      ASSERT_NE(id_a, 0u);
      ASSERT_NE(id_b, 0u);
    }
  }
  const Track* a = find_id(*t, id_a);
  const Track* b = find_id(*t, id_b);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_GT(a->position_mm().x_mm, 1500);  // A is now on the right
  EXPECT_LT(b->position_mm().x_mm, -1500);
  EXPECT_EQ(confirmed(*t), 2);
  EXPECT_GT(t->ambiguous(), 0u);  // the merged blob was not used to update either track
}

// Two people side by side (red on the left, blue on the right); in one frame the measurements are
// nearly equidistant, the left one slightly nearer the red track but blue. Position alone gives it
// to the red track (a swap); with the colour term each track keeps its own colour.
std::uint32_t red_track_blue_after_ambiguity(int colour_sigma) {
  TrackParams p;
  p.colour_sigma = colour_sigma;
  auto t = make_tracker(p);
  auto coloured = [](Measurement m, std::uint8_t r, std::uint8_t b) {
    m.rgb[0] = r;
    m.rgb[1] = 40;
    m.rgb[2] = b;
    m.has_colour = true;
    return m;
  };
  for (int k = 0; k < 20; ++k) {
    Measurement m[2] = {coloured(meas_at(-30, 0, 4000), 200, 30), coloured(meas_at(30, 0, 4000), 30, 200)};
    t->step(m, 2);
  }
  Measurement amb[2] = {coloured(meas_at(-2, 0, 4000), 30, 200), coloured(meas_at(3, 0, 4000), 200, 30)};
  t->step(amb, 2);
  for (int i = 0; i < Tracker::capacity(); ++i) {
    const Track& tr = t->track(i);
    if (tr.used && tr.confirmed && tr.position_mm().x_mm < 0) return static_cast<std::uint32_t>(tr.rgb_q4[2] / 16);
  }
  return 999;
}

TEST(TrackTracker, ColourKeepsIdentitiesWherePositionIsAmbiguous) {
  EXPECT_LT(red_track_blue_after_ambiguity(16), 40u) << "the left (red) track took the red measurement";
  EXPECT_GT(red_track_blue_after_ambiguity(0), 60u) << "without colour it takes the nearer, blue one";
}

TEST(TrackTracker, MorePeopleThanTheTableHoldsAreCountedNotTracked) {
  auto t = make_tracker();
  std::vector<Measurement> m;
  for (int i = 0; i < hc::cap::kMaxMeasurements; ++i) m.push_back(meas_at(-6000 + 200.0 * i, 0, 6000));
  for (int k = 0; k < 5; ++k) t->step(m.data(), static_cast<int>(m.size()));
  EXPECT_EQ(confirmed(*t), hc::cap::kMaxTracks);
  EXPECT_GT(t->table_full(), 0u);
  t->step(m.data(), 1000);  // more than kMaxMeasurements: clipped, not overrun
  EXPECT_EQ(confirmed(*t), hc::cap::kMaxTracks);
}

TEST(TrackTracker, FollowsAWalkerWithSmallError) {
  auto t = make_tracker();
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 1.0);
  double max_err = 0;
  for (int k = 0; k < 200; ++k) {
    const double x = -2000 + 30.0 * k, z = 5000 - 5.0 * k;
    Measurement m = meas_at(x, 300, z);
    m.u_q4 += static_cast<int>(noise(rng) * 16);
    m.v_q4 += static_cast<int>(noise(rng) * 16);
    m.d_q8 += static_cast<int>(noise(rng) * 32);
    t->step(&m, 1);
    if (k > 30) {
      const Track* tr = find_id(*t, 1);
      ASSERT_NE(tr, nullptr) << "frame " << k;
      const Vec3Mm p = tr->position_mm();
      max_err = std::max({max_err, std::fabs(p.x_mm - x), std::fabs(p.z_mm - z)});
    }
  }
  EXPECT_LT(max_err, 150.0);  // within 3% of 5 m
}

}  // namespace
}  // namespace hc::fw
