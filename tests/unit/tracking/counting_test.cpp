// tests/unit/tracking/counting_test.cpp — the count-line rule: crossings, hysteresis, U-turns, segment ends, height filter, hand-over.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "firmware/counting.hpp"

namespace hc::fw {
namespace {

// A line across the floor 3 m below the camera (y down), from x=-1000 to x=1000 at z=4000;
// "in" is toward the camera (smaller z).
CountLineDef door(std::int32_t min_height_mm = 0) {
  CountLineDef l;
  std::strcpy(l.name, "door");
  l.p0 = {-1000, 3000, 4000};
  l.p1 = {1000, 3000, 4000};
  l.in_side = {0, 3000, 3000};
  l.hysteresis_mm = 300;
  l.min_height_mm = min_height_mm;
  return l;
}

struct Totals {
  int in = 0, out = 0;
};

// Walks one track (slot 0, id) through (x, z) positions, person's centre 1 m above the floor.
template <class XZs>
Totals walk_path(Counter& c, std::uint32_t id, const XZs& xzs, std::int32_t h = 1700) {
  // the floor is y = 3000 (y down): a person h tall has the head at y = 3000 - h
  Totals t;
  for (const auto& [x, z] : xzs) {
    c.begin_frame();
    Counter::Crossing cr[4];
    const int n = c.observe(0, id, {x, 2000, z}, {x, 3000 - h, z}, cr, 4);
    for (int i = 0; i < n; ++i) (cr[i].in ? t.in : t.out) += 1;
    c.end_frame();
  }
  return t;
}
Totals walk_xz(Counter& c, std::uint32_t id, std::initializer_list<std::pair<int, int>> xzs) { return walk_path(c, id, xzs); }

// The same at a fixed x, through z positions.
Totals walk(Counter& c, std::uint32_t id, std::initializer_list<int> zs, std::int32_t x = 0, std::int32_t h = 1700) {
  std::vector<std::pair<int, int>> xzs;
  for (int z : zs) xzs.emplace_back(x, z);
  return walk_path(c, id, xzs, h);
}

TEST(TrackCounting, SomeoneWalkingAlongTheLineInsideTheBandWhoStepsOffItHasCrossedNothing) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  // Picked up 200 mm on the "out" side of the line (inside the 300 mm band), walks 1.6 m along it,
  // then steps off toward the camera: 500 mm across, 1.6 m along -> not a crossing.
  Totals t = walk_xz(*c, 1, {{-800, 4200}, {-400, 4200}, {0, 4250}, {400, 4200}, {800, 4000}, {800, 3700}, {800, 3500}});
  EXPECT_EQ(t.in + t.out, 0);
  // The same pickup, walking across the line at 45 deg (within 60 deg of its normal): counted in.
  t = walk_xz(*c, 2, {{-800, 4200}, {-600, 4000}, {-400, 3800}, {-200, 3600}});
  EXPECT_EQ(t.in, 1);
  EXPECT_EQ(t.out, 0);
  // Seen clear of the band first, then walking along the line within it and off it: counted as usual.
  t = walk_xz(*c, 3, {{-800, 4600}, {-600, 4200}, {-200, 4200}, {200, 4200}, {600, 4200}, {800, 3600}});
  EXPECT_EQ(t.in, 1);
}

TEST(TrackCounting, CrossingInAndOut) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  std::int64_t s;
  bool within;
  c->line_coords(0, {0, 3000, 3500}, s, within);
  EXPECT_EQ(s, 500);
  EXPECT_TRUE(within);
  Totals t = walk(*c, 1, {5000, 4600, 4200, 3900, 3600, 3400});
  EXPECT_EQ(t.in, 1);
  EXPECT_EQ(t.out, 0);
  t = walk(*c, 1, {3600, 4000, 4400});
  EXPECT_EQ(t.in, 0);
  EXPECT_EQ(t.out, 1);
}

TEST(TrackCounting, ATrackPickedUpInsideTheBandCountsWhenItLeavesOnTheOtherSide) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  // First seen 150 mm before the line on the "out" side (confirmed late), then walks in.
  Totals t = walk(*c, 1, {4150, 3900, 3600, 3400});
  EXPECT_EQ(t.in, 1);
  EXPECT_EQ(t.out, 0);
  // First seen 150 mm past the line on the "in" side, walks on in: nothing to count.
  t = walk(*c, 2, {3850, 3600, 3400});
  EXPECT_EQ(t.in + t.out, 0);
  // Picked up in the band and turning back to where it came from: nothing.
  t = walk(*c, 3, {4150, 4050, 4400, 4800});
  EXPECT_EQ(t.in + t.out, 0);
}

// Walks one track through z positions at x = 0, giving the counter the velocity between them.
Totals walk_with_velocity(Counter& c, std::uint32_t id, std::initializer_list<int> zs) {
  Totals t;
  int last = *zs.begin();
  bool first = true;
  for (int z : zs) {
    const int step = first ? (*(zs.begin() + 1) - z) : z - last;  // mm per frame (the first: the next step)
    const Vec3Mm vel_q4{0, 0, step * 16};
    c.begin_frame();
    Counter::Crossing cr[4];
    const int n = c.observe(0, id, {0, 2000, z}, {0, 1300, z}, cr, 4, true, &vel_q4);
    for (int i = 0; i < n; ++i) (cr[i].in ? t.in : t.out) += 1;
    c.end_frame();
    last = z;
    first = false;
  }
  return t;
}

TEST(TrackCounting, ATrackPickedUpJustPastTheLineWhileWalkingAcrossItCounts) {
  const CountLineDef l = door();
  // 0.3 m/s at 15 frames/s = 20 mm per frame = 320 in mm/frame x 16.
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0, 1, 320));
  // First seen 150 mm past the line on the "in" side, walking in at 40 mm per frame: it came from
  // the "out" side, so it has crossed.
  Totals t = walk_with_velocity(*c, 1, {3850, 3810, 3770, 3730, 3690, 3650});
  EXPECT_EQ(t.in, 1);
  EXPECT_EQ(t.out, 0);
  // The same, walking out (away from the camera) from 150 mm on the "out" side: an "out".
  t = walk_with_velocity(*c, 2, {4150, 4190, 4230, 4270, 4310, 4350});
  EXPECT_EQ(t.out, 1);
  EXPECT_EQ(t.in, 0);
  // Slower than the pickup speed (10 mm per frame) at the same place: the side it is on, nothing.
  t = walk_with_velocity(*c, 3, {3850, 3840, 3830, 3820, 3810, 3800, 3750, 3700, 3650});
  EXPECT_EQ(t.in + t.out, 0);
  // Rule off (0): the side it is on, as before.
  auto off = std::make_unique<Counter>();
  ASSERT_TRUE(off->init(&l, 1, nullptr, 0, 1, 0));
  t = walk_with_velocity(*off, 1, {3850, 3810, 3770, 3730, 3690, 3650});
  EXPECT_EQ(t.in + t.out, 0);
  EXPECT_FALSE(off->init(&l, 1, nullptr, 0, 1, -1));
}

// Walks one track through (x, z) positions, giving the counter the velocity between them.
Totals walk_xz_with_velocity(Counter& c, std::uint32_t id, const std::vector<std::pair<int, int>>& xzs) {
  Totals t;
  for (std::size_t i = 0; i < xzs.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i == 0 ? 1 : i;  // the first: the next step
    const Vec3Mm vel_q4{(xzs[b].first - xzs[a].first) * 16, 0, (xzs[b].second - xzs[a].second) * 16};
    const auto [x, z] = xzs[i];
    c.begin_frame();
    Counter::Crossing cr[4];
    const int n = c.observe(0, id, {x, 2000, z}, {x, 1300, z}, cr, 4, true, &vel_q4);
    for (int k = 0; k < n; ++k) (cr[k].in ? t.in : t.out) += 1;
    c.end_frame();
  }
  return t;
}

TEST(TrackCounting, ATrackPickedUpInsideTheBandWalkingAlongTheLineTakesNoSide) {
  const CountLineDef l = door();
  // First seen 150 mm on the "in" side, walking along the line at 100 mm per frame, then turning
  // off it to the "out" side after 400 mm along and 500 mm across (within 60 deg of the normal).
  // It may have walked inside the band since it came into view, as the truth sees such a person:
  // no side yet, so the first side it leaves the band on counts nothing.
  const std::vector<std::pair<int, int>> path = {{-800, 3850}, {-700, 3850}, {-600, 3850}, {-500, 3900}, {-450, 4100}, {-400, 4350}};
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0, 1, 320));
  Totals t = walk_xz_with_velocity(*c, 1, path);
  EXPECT_EQ(t.in + t.out, 0);
  // With the pickup rule off it takes the side it is on ("in") and counts an "out".
  auto off = std::make_unique<Counter>();
  ASSERT_TRUE(off->init(&l, 1, nullptr, 0, 1, 0));
  t = walk_xz_with_velocity(*off, 1, path);
  EXPECT_EQ(t.out, 1);
  // Walking along slower than the pickup speed (10 mm per frame): the side it is on, as before.
  t = walk_xz_with_velocity(*c, 2, {{-800, 3850}, {-790, 3850}, {-780, 3850}, {-700, 3950}, {-650, 4150}, {-600, 4350}});
  EXPECT_EQ(t.out, 1);
  // Along and across at 45 deg (walking across the line): the side it walks away from, as before.
  t = walk_xz_with_velocity(*c, 3, {{-800, 3850}, {-750, 3900}, {-700, 3950}, {-650, 4000}, {-600, 4050}, {-550, 4100}, {-500, 4150}, {-450, 4200}, {-400, 4350}});
  EXPECT_EQ(t.out, 1);
}

TEST(TrackCounting, LingeringAndUTurnInsideTheBandCountNothing) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  // Out side, then dither across the line but never 300 mm past it, then back out.
  Totals t = walk(*c, 1, {5000, 4400, 4100, 3900, 3801, 4100, 3850, 4250, 4600});
  EXPECT_EQ(t.in + t.out, 0);
  // Starting on the line: the first side is taken without counting.
  t = walk(*c, 2, {4000, 3600, 3500});
  EXPECT_EQ(t.in + t.out, 0);
  // Cross and come back: both count.
  t = walk(*c, 3, {4500, 3500, 4500});
  EXPECT_EQ(t.in, 1);
  EXPECT_EQ(t.out, 1);
}

TEST(TrackCounting, WithConfirmFramesAPokePastTheBandThatComesBackCountsNothing) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0, 3));
  // Out side; one frame 350 mm past the line (a track overshooting a U-turn), back inside the band,
  // then out again: nothing was crossed for good.
  Totals t = walk(*c, 1, {5000, 4400, 3650, 3850, 4100, 4400});
  EXPECT_EQ(t.in + t.out, 0);
  // A real crossing counts on its third frame beyond the band (dips inside the band don't undo it).
  c->begin_frame();
  t = walk(*c, 2, {5000, 4400, 3600, 3800, 3650});
  EXPECT_EQ(t.in, 0) << "only two frames beyond the band so far";
  t = walk(*c, 2, {3500});
  EXPECT_EQ(t.in, 1);
  EXPECT_EQ(t.out, 0);
  // The same poke with confirm_frames 1 counts an "in" and an "out".
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0, 1));
  t = walk(*c, 3, {5000, 4400, 3650, 3850, 4100, 4400});
  EXPECT_EQ(t.in, 1);
  EXPECT_EQ(t.out, 1);
  EXPECT_FALSE(c->init(&l, 1, nullptr, 0, 0));
}

TEST(TrackCounting, PassingBesideTheSegmentDoesNotCount) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  Totals t = walk(*c, 1, {5000, 3000}, 1500);  // x = 1.5 m: beyond p1
  EXPECT_EQ(t.in + t.out, 0);
  t = walk(*c, 1, {5000}, 1500);  // side was taken (in -> out) though
  EXPECT_EQ(t.in + t.out, 0);
}

TEST(TrackCounting, HeightFilterSkipsChildrenAndCarts) {
  const CountLineDef l = door(1200);
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  EXPECT_EQ(walk(*c, 1, {5000, 3000}, 0, 1000).in, 0);
  EXPECT_EQ(walk(*c, 2, {5000, 3000}, 0, 1500).in, 1);
  EXPECT_EQ(c->height_above_floor(0, {0, 1300, 4000}), 1700);
}

TEST(TrackCounting, IdSwitchWhileCrossingCountsOnce) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  // Track 1 approaches on the out side and is lost just before the line...
  Totals t = walk(*c, 1, {5000, 4600, 4300});
  walk(*c, 0, {0, 0});  // two frames with nothing (id 0 = no confirmed track)
  // ...a new track 2 appears nearby and finishes the crossing: one "in", not zero.
  Counter::Crossing cr[2];
  int in = 0;
  for (int z : {4000, 3700, 3500}) {
    c->begin_frame();
    const int n = c->observe(5, 2, {0, 2000, z}, {0, 1300, z}, cr, 2);
    for (int i = 0; i < n; ++i) in += cr[i].in;
    c->end_frame();
  }
  EXPECT_EQ(t.in + t.out, 0);
  EXPECT_EQ(in, 1);
  EXPECT_EQ(c->handovers(), 1u);
  // A person already counted whose track is replaced on the in side is not counted again.
  int again = 0;
  for (int z : {3400, 3300}) {
    c->begin_frame();
    const int n = c->observe(7, 3, {0, 2000, z}, {0, 1300, z}, cr, 2);
    for (int i = 0; i < n; ++i) again += 1;
    c->end_frame();
  }
  EXPECT_EQ(again, 0);
}

// One frame of one track in `slot`; `measured` false = predicted only. Returns (in, out) of this
// frame, including any pending crossings end_frame() settles.
Totals frame(Counter& c, int slot, std::uint32_t id, int z, bool measured, std::int32_t x = 0) {
  Totals t;
  c.begin_frame();
  Counter::Crossing cr[4];
  std::uint32_t ids[4];
  int n = id ? c.observe(slot, id, {x, 2000, z}, {x, 1300, z}, cr, 4, measured) : 0;
  for (int i = 0; i < n; ++i) (cr[i].in ? t.in : t.out) += 1;
  n = c.end_frame(cr, ids, 4);
  for (int i = 0; i < n; ++i) (cr[i].in ? t.in : t.out) += 1;
  return t;
}

// One frame of two tracks: slot 0 (id 1, at z0, 0 = not seen; measured or predicted only) and
// slot 1 (id 2, measured, at z1, 200 mm beside it). Returns the "in" crossings of the frame.
int two_tracks(Counter& c, int z0, bool measured0, int z1) {
  c.begin_frame();
  Counter::Crossing cr[4];
  std::uint32_t ids[4];
  int n = z0 ? c.observe(0, 1, {0, 2000, z0}, {0, 1300, z0}, cr, 4, measured0) : 0;
  n += c.observe(1, 2, {200, 2000, z1}, {200, 1300, z1}, cr + n, 4 - n, true);
  int in = 0;
  for (int i = 0; i < n; ++i) in += cr[i].in;
  n = c.end_frame(cr, ids, 4);
  for (int i = 0; i < n; ++i) in += cr[i].in;
  return in;
}

TEST(TrackCounting, ACrossingMadeWhilePredictedOnlyCountsWhenAMeasurementConfirmsIt) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  int in = 0;
  for (int z : {5000, 4600}) in += frame(*c, 0, 1, z, true).in;
  for (int z : {4200, 3800, 3500}) in += frame(*c, 0, 1, z, false).in;  // coasting across the line
  EXPECT_EQ(in, 0);
  EXPECT_EQ(frame(*c, 0, 1, 3400, true).in, 1);  // measured past it: counted now, once
  EXPECT_EQ(frame(*c, 0, 1, 3300, true).in, 0);
  EXPECT_EQ(c->pending_dropped(), 0u);
}

TEST(TrackCounting, APredictedCrossingUndoneByAMeasurementOnTheOldSideCountsNothing) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  Totals t;
  for (int z : {5000, 4600}) t.in += frame(*c, 0, 1, z, true).in;
  for (int z : {4200, 3600}) t.in += frame(*c, 0, 1, z, false).in;  // the prediction ran on...
  for (int z : {4400, 4700}) {  // ...but the person had stopped before the line
    const Totals f = frame(*c, 0, 1, z, true);
    t.in += f.in;
    t.out += f.out;
  }
  EXPECT_EQ(t.in, 0);
  EXPECT_EQ(t.out, 0);
  EXPECT_EQ(c->pending_dropped(), 1u);
}

TEST(TrackCounting, APredictedCrossingOfATrackLostForGoodCountsLateUnlessAnotherTrackCountedIt) {
  const CountLineDef l = door();
  {  // Alone: counted kHandoverFrames after the track is lost.
    auto c = std::make_unique<Counter>();
    ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
    int in = 0;
    for (int z : {5000, 4600}) in += frame(*c, 0, 1, z, true).in;
    for (int z : {4200, 3600}) in += frame(*c, 0, 1, z, false).in;
    int late_at = -1;
    for (int k = 0; k < Counter::kHandoverFrames + 5; ++k) {
      const int n = frame(*c, 0, 0, 0, true).in;
      if (n > 0 && late_at < 0) late_at = k;
      in += n;
    }
    EXPECT_EQ(in, 1);
    EXPECT_EQ(late_at, Counter::kHandoverFrames);  // lost in frame 0, settled kHandoverFrames later
  }
  {  // A second track (slot 1) on the same person counted that crossing from measurements: the
     // coasting one (slot 0, e.g. left behind by an ID swap) is not counted again.
    auto c = std::make_unique<Counter>();
    ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
    int in = 0;
    auto both = [&](int z0, bool m0, int z1) { in += two_tracks(*c, z0, m0, z1); };
    both(5000, true, 5100);
    both(4600, true, 4700);
    both(4200, false, 4300);
    both(3600, false, 4000);  // slot 0 coasts across
    both(0, false, 3600);     // slot 1, measured, counts; slot 0 is lost
    for (int k = 0; k < Counter::kHandoverFrames + 5; ++k) both(0, false, 3300 - 10 * k);
    EXPECT_EQ(in, 1);
    EXPECT_EQ(c->pending_dropped(), 1u);
  }
}

TEST(TrackCounting, APersonAheadInAQueueDoesNotHideAPredictedCrossingBehindThem) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  int in = 0;
  auto both = [&](int z0, bool m0, int z1) { in += two_tracks(*c, z0, m0, z1); };
  both(5400, true, 4600);
  both(5000, true, 4200);
  both(4600, true, 3600);  // slot 1, ahead, counts from measurements
  both(4200, false, 3300);
  both(3600, false, 3000);  // slot 0, 600 mm behind, coasts across after it
  for (int k = 0; k < Counter::kHandoverFrames + 5; ++k) both(0, false, 2900 - 10 * k);
  EXPECT_EQ(in, 2);
  EXPECT_EQ(c->pending_dropped(), 0u);
}

TEST(TrackCounting, FlushSettlesTheCrossingsStillPendingAtTheEndOfARecording) {
  const CountLineDef l = door();
  auto c = std::make_unique<Counter>();
  ASSERT_TRUE(c->init(&l, 1, nullptr, 0));
  int in = 0;
  for (int z : {5000, 4600}) in += frame(*c, 0, 1, z, true).in;
  for (int z : {4200, 3600}) in += frame(*c, 0, 1, z, false).in;
  Counter::Crossing cr[4];
  std::uint32_t ids[4] = {};
  ASSERT_EQ(c->flush(cr, ids, 4), 1);
  EXPECT_TRUE(cr[0].in);
  EXPECT_EQ(ids[0], 1u);
  EXPECT_EQ(c->flush(cr, ids, 4), 0);  // settled once
}

TEST(TrackCounting, RejectsDegenerateLinesAndTooMany) {
  auto c = std::make_unique<Counter>();
  CountLineDef l = door();
  l.p1 = l.p0;
  EXPECT_FALSE(c->init(&l, 1, nullptr, 0));
  l = door();
  l.in_side = {500, 3000, 4000};  // on the line
  EXPECT_FALSE(c->init(&l, 1, nullptr, 0));
  CountLineDef many[hc::cap::kMaxLines + 1];
  for (auto& m : many) m = door();
  EXPECT_FALSE(c->init(many, hc::cap::kMaxLines + 1, nullptr, 0));
  EXPECT_TRUE(c->init(many, hc::cap::kMaxLines, nullptr, 0));
}

TEST(TrackCounting, ZoneBoxIsInclusive) {
  ZoneDef z;
  z.min = {-1000, 0, 2000};
  z.max = {1000, 3000, 5000};
  EXPECT_TRUE(Counter::in_zone(z, {1000, 0, 2000}));
  EXPECT_FALSE(Counter::in_zone(z, {1001, 0, 2000}));
  EXPECT_FALSE(Counter::in_zone(z, {0, 0, 5001}));
}

}  // namespace
}  // namespace hc::fw
