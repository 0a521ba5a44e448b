// tests/unit/sim/sim_truth_test.cpp — count-line rule, events against trajectories, zones, replay round trip.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "commands/commands.hpp"
#include "replay/replay_camera.hpp"
#include "replay/replay_truth.hpp"
#include "replay/replay_writer.hpp"
#include "sim/scene.hpp"
#include "sim/sim_camera.hpp"
#include "support/temp_dir.hpp"

namespace {

using hc::drivers::sim::LineGeom;

LineGeom simple_line() {
  // Along x from (0,0,5000) to (2000,0,5000); floor plane y = 0; in side toward +z.
  LineGeom g;
  g.p0[2] = g.p1[2] = 5000;
  g.p1[0] = 2000;
  g.in_side[0] = 1000;
  g.in_side[2] = 6000;
  g.hysteresis_mm = 300;
  EXPECT_TRUE(hc::drivers::sim::prepare_line(g));
  return g;
}

int feed(const LineGeom& g, std::int8_t& side, double x, double z, std::int32_t h = 1700) {
  const double p[3] = {x, -900, z};  // CoG 900 mm above the floor: does not change s
  return hc::drivers::sim::line_side_update(g, side, p, h);
}

TEST(SimLineRule, CountsCrossingsWithHysteresisAndIgnoresTheFirstSide) {
  const LineGeom g = simple_line();
  std::int8_t side = 0;
  EXPECT_EQ(feed(g, side, 1000, 4000), 0);  // first seen on the out side: not counted
  EXPECT_EQ(side, -1);
  EXPECT_EQ(feed(g, side, 1000, 5200), 0);  // inside the band
  EXPECT_EQ(feed(g, side, 1000, 5299), 0);
  EXPECT_EQ(feed(g, side, 1000, 5300), 1);  // s = +300: one "in"
  EXPECT_EQ(feed(g, side, 1000, 5600), 0);
  EXPECT_EQ(feed(g, side, 1000, 4900), 0);  // U-turn inside the band: nothing
  EXPECT_EQ(feed(g, side, 1000, 5400), 0);
  EXPECT_EQ(feed(g, side, 1000, 4700), -1);  // back out: one "out"
  // Past the end of the segment (t > 1): side changes, nothing counted.
  EXPECT_EQ(feed(g, side, 2500, 5500), 0);
  EXPECT_EQ(side, 1);
  EXPECT_EQ(feed(g, side, 2500, 4500), 0);
  EXPECT_EQ(side, -1);
  // Too short for a min_height line.
  LineGeom tall = g;
  tall.min_height_mm = 1200;
  std::int8_t s2 = 0;
  feed(tall, s2, 1000, 4000, 1100);
  EXPECT_EQ(feed(tall, s2, 1000, 5500, 1100), 0);
  EXPECT_EQ(s2, 1);
  EXPECT_EQ(feed(tall, s2, 1000, 4500, 1300), -1);
  LineGeom bad;
  EXPECT_FALSE(hc::drivers::sim::prepare_line(bad));  // all three points equal
}

// An independent implementation of firmware/counting.hpp's rule, for checking the event list.
struct RefLine {
  double p0[3], d[3], n[3], len2;
  int hyst, min_h;
};
RefLine ref_from(const LineGeom& g) {
  RefLine r{};
  double q[3];
  for (int i = 0; i < 3; ++i) {
    r.p0[i] = g.p0[i];
    r.d[i] = g.p1[i] - g.p0[i];
    q[i] = g.in_side[i] - g.p0[i];
  }
  r.len2 = r.d[0] * r.d[0] + r.d[1] * r.d[1] + r.d[2] * r.d[2];
  // n = d x (q x d) normalised: in the plane, perpendicular to d, toward in_side.
  const double c[3] = {q[1] * r.d[2] - q[2] * r.d[1], q[2] * r.d[0] - q[0] * r.d[2], q[0] * r.d[1] - q[1] * r.d[0]};
  double n[3] = {r.d[1] * c[2] - r.d[2] * c[1], r.d[2] * c[0] - r.d[0] * c[2], r.d[0] * c[1] - r.d[1] * c[0]};
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (int i = 0; i < 3; ++i) r.n[i] = n[i] / l;
  r.hyst = g.hysteresis_mm;
  r.min_h = g.min_height_mm;
  return r;
}

// A small camera for tests of the scene's geometry only (no rendering).
hc::hal::CameraInfo geometry_only() {
  hc::hal::CameraInfo info;
  info.width = 64;
  info.height = 48;
  info.focal_px = 51.35;
  info.cx_px = 31.5;
  info.cy_px = 23.5;
  info.baseline_mm = 120;
  info.fps = 15;
  return info;
}

TEST(SimTruth, EventListMatchesTheCrossingsOfTheTrajectories) {
  hc::drivers::sim::Scenario sc;
  std::string err;
  ASSERT_TRUE(hc::drivers::sim::load_scenario(std::string(HC_SOURCE_DIR) + "/board/host-sim/scenarios/uturns.ini", sc, err))
      << err;
  hc::drivers::sim::Scene scene;
  ASSERT_TRUE(scene.init(sc, geometry_only(), 0, err)) << err;
  std::vector<RefLine> lines;
  for (int k = 0; k < scene.line_count(); ++k) lines.push_back(ref_from(scene.line(k)));
  std::map<std::pair<int, int>, int> side;  // (id, line) -> side
  auto observe = [&](std::vector<std::tuple<int, int, bool>>* out) {
    for (int slot = 0; slot < hc::drivers::sim::kMaxPeople; ++slot) {
      const auto& p = scene.person(slot);
      if (!p.active) continue;
      for (std::size_t k = 0; k < lines.size(); ++k) {
        const RefLine& L = lines[k];
        double r[3];
        for (int i = 0; i < 3; ++i) r[i] = std::round(p.cog_cam[i]) - L.p0[i];
        const double s = r[0] * L.n[0] + r[1] * L.n[1] + r[2] * L.n[2];
        const double t = (r[0] * L.d[0] + r[1] * L.d[1] + r[2] * L.d[2]) / L.len2;
        auto key = std::make_pair(p.id, static_cast<int>(k));
        const int before = side.count(key) ? side[key] : 0;
        int now = before;
        if (s >= L.hyst) now = 1;
        if (s <= -L.hyst) now = -1;
        side[key] = now;
        if (out != nullptr && before != 0 && now != before && t >= 0 && t <= 1 &&
            (L.min_h == 0 || p.height_mm >= L.min_h))
          out->emplace_back(p.id, static_cast<int>(k), now > 0);
      }
    }
  };
  observe(nullptr);  // frame 0: first sides
  int total = 0, ins = 0, outs = 0;
  std::map<int, int> per_person;
  for (int f = 1; f < 600; ++f) {
    // People spawned during this step take their first side in spawn (like the reference below
    // on its first sight of them): the reference sees their first position now.
    scene.step();
    std::vector<std::tuple<int, int, bool>> expect;
    observe(&expect);
    std::vector<std::tuple<int, int, bool>> got;
    for (int e = 0; e < scene.event_count(); ++e)
      got.emplace_back(scene.event(e).id, scene.event(e).line, scene.event(e).in);
    ASSERT_EQ(got, expect) << "frame " << f;
    total += static_cast<int>(got.size());
    for (auto& g : got) {
      (std::get<2>(g) ? ins : outs)++;
      per_person[std::get<0>(g)]++;
    }
  }
  EXPECT_GT(ins, 3);
  EXPECT_GT(outs, 3);
  int crossed_back = 0;  // U-turns across a line: the same person counted in and out
  for (auto& [id, n] : per_person) crossed_back += n >= 2;
  EXPECT_GT(crossed_back, 0) << total << " events";
}

TEST(SimTruth, PeopleNeverJumpBetweenFloorHeights) {
  // Each frame a person's floor height changes by at most their step along the floor (the ramp is
  // at 45 degrees): nobody walks through the ramp's front face and comes out on top of it.
  for (const char* name : {"dense.ini", "groups.ini"}) {
    hc::drivers::sim::Scenario sc;
    std::string err;
    ASSERT_TRUE(hc::drivers::sim::load_scenario(std::string(HC_SOURCE_DIR) + "/board/host-sim/scenarios/" + name, sc, err))
        << err;
    sc.route_weights[0] = 1;  // ground_long, which passes beside the ramp, for everyone
    for (int r = 1; r < 4; ++r) sc.route_weights[r] = 0;
    hc::drivers::sim::Scene scene;
    ASSERT_TRUE(scene.init(sc, geometry_only(), 0, err)) << err;
    std::map<int, std::array<double, 3>> last;  // id -> foot point
    int steps = 0, far_end = 0;
    for (int f = 0; f < 1500; ++f) {
      scene.step();
      for (int slot = 0; slot < hc::drivers::sim::kMaxPeople; ++slot) {
        const auto& p = scene.person(slot);
        if (!p.active) continue;
        auto it = last.find(p.id);
        if (it != last.end()) {
          const auto& q = it->second;
          const double along = std::hypot(p.fx - q[0], p.fy - q[1]);
          ASSERT_LE(std::fabs(p.fz - q[2]), along + 1.0) << name << " person " << p.id << " frame " << f << " at ("
                                                          << p.fx << ", " << p.fy << ")";
          ++steps;
          far_end += p.fy > hc::drivers::sim::kRampY0;
        }
        last[p.id] = {p.fx, p.fy, p.fz};
      }
    }
    EXPECT_GT(steps, 1000) << name;
    EXPECT_GT(far_end, 100) << name << ": people must reach the part beside the ramp";
  }
}

// dense.ini's scene (geometry only) with the given personal space.
void init_dense(double personal_space_mm, hc::drivers::sim::Scene& scene) {
  hc::drivers::sim::Scenario sc;
  std::string err;
  EXPECT_TRUE(hc::drivers::sim::load_scenario(std::string(HC_SOURCE_DIR) + "/board/host-sim/scenarios/dense.ini", sc, err))
      << err;
  sc.personal_space_mm = personal_space_mm;
  EXPECT_TRUE(scene.init(sc, geometry_only(), 0, err)) << err;
}

// Share of (person, frame) pairs, frames 60-600 of dense.ini, with someone else on the same floor
// closer than 300 mm (centre to centre on the floor: bodies overlapping).
double overlapping_share(double personal_space_mm) {
  hc::drivers::sim::Scene scene;
  init_dense(personal_space_mm, scene);
  long pairs = 0, close = 0;
  for (int f = 0; f < 600; ++f) {
    scene.step();
    if (f < 60) continue;  // the initial people are placed at random, some on top of each other
    for (int a = 0; a < hc::drivers::sim::kMaxPeople; ++a) {
      const auto& p = scene.person(a);
      if (!p.active) continue;
      ++pairs;
      for (int b = 0; b < hc::drivers::sim::kMaxPeople; ++b) {
        const auto& q = scene.person(b);
        if (b == a || !q.active || std::fabs(p.fz - q.fz) > 300) continue;
        if (std::hypot(p.fx - q.fx, p.fy - q.fy) < 300) {
          ++close;
          break;
        }
      }
    }
  }
  EXPECT_GT(pairs, 5000);
  return pairs > 0 ? static_cast<double>(close) / static_cast<double>(pairs) : 1.0;
}

TEST(SimTruth, WithPersonalSpacePeopleDoNotWalkThroughEachOther) {
  const double off = overlapping_share(0), on = overlapping_share(450);
  std::printf("dense.ini: people overlapping someone (< 300 mm): %.2f %% without personal space, %.2f %% with 450 mm\n",
              100 * off, 100 * on);
  EXPECT_GT(off, 0.01);       // the crowd of dense.ini walks through itself without the rule
  EXPECT_LT(on, 0.2 * off);   // and mostly keeps apart with it
}

// Share of walking steps (frames 60-600 of dense.ini, personal space on) that are a lone stop: a
// person not dwelling who stood still for exactly one frame between two moving frames.
double lone_stop_share(double personal_space_mm) {
  hc::drivers::sim::Scene scene;
  init_dense(personal_space_mm, scene);
  constexpr int kN = hc::drivers::sim::kMaxPeople;
  std::int32_t id[kN] = {};
  double s[kN] = {};
  int moved[kN][2] = {};  // the last two frames: 1 moved, 0 still, -1 unknown
  long steps = 0, lone = 0;
  for (int a = 0; a < kN; ++a) moved[a][0] = moved[a][1] = -1;
  for (int f = 0; f < 600; ++f) {
    scene.step();
    for (int a = 0; a < kN; ++a) {
      const auto& p = scene.person(a);
      if (!p.active || p.id != id[a] || p.dwell_frames > 0) {
        id[a] = p.active ? p.id : 0;
        s[a] = p.s_mm;
        moved[a][0] = moved[a][1] = -1;
        continue;
      }
      const int now = std::fabs(p.s_mm - s[a]) > 1e-9 ? 1 : 0;
      s[a] = p.s_mm;
      if (f >= 60) {
        ++steps;
        if (now == 1 && moved[a][1] == 0 && moved[a][0] == 1) ++lone;
      }
      moved[a][0] = moved[a][1];
      moved[a][1] = now;
    }
  }
  EXPECT_GT(steps, 5000);
  return steps > 0 ? static_cast<double>(lone) / static_cast<double>(steps) : 1.0;
}

TEST(SimTruth, WithPersonalSpaceFollowersKeepPaceRatherThanStopAndGo) {
  // Before 2026-12-25 a follower closer than two personal spaces waited a whole frame and then took
  // a whole step: 7.3 % of dense.ini's steps at 300 mm were such lone stops, a jerk no walker makes.
  const double share = lone_stop_share(300);
  std::printf("dense.ini, personal space 300 mm: lone one-frame stops %.2f %% of walking steps\n", 100 * share);
  EXPECT_LT(share, 0.01);
}

TEST(SimScenario, SetOverridesOneKeyAndKeepsTheRest) {
  hc::drivers::sim::Scenario sc;
  std::string err;
  ASSERT_TRUE(hc::drivers::sim::parse_scenario("seed = 4\npersonal_space_mm = 0\narrival_per_min = 12\n", "t", sc, err)) << err;
  ASSERT_TRUE(hc::drivers::sim::override_scenario("personal_space_mm=300", "--set", sc, err)) << err;
  EXPECT_EQ(sc.personal_space_mm, 300);
  EXPECT_EQ(sc.seed, 4u);
  EXPECT_EQ(sc.arrival_per_min, 12);
  EXPECT_FALSE(hc::drivers::sim::override_scenario("personal_space_mm=-5", "--set", sc, err));
  EXPECT_EQ(sc.personal_space_mm, 300) << "a rejected override leaves the scenario as it was";
  EXPECT_FALSE(hc::drivers::sim::override_scenario("no_such_key=1", "--set", sc, err));
  EXPECT_NE(err.find("--set:1"), std::string::npos) << err;
}

TEST(SimTruth, ZoneOccupancyCountsPeopleWhoseCogIsInTheBox) {
  hc::drivers::sim::Scenario sc;
  std::string err;
  ASSERT_TRUE(hc::drivers::sim::parse_scenario("initial_people = 20\nzone.all.rect = -8900,-1000,5900,17800\n"
                                               "zone.none.rect = 100000,100000,100100,100100\n",
                                               "t", sc, err))
      << err;
  hc::hal::CameraInfo info;
  info.width = 32;
  info.height = 24;
  info.focal_px = 25.675;
  info.cx_px = 15.5;
  info.cy_px = 11.5;
  info.baseline_mm = 120;
  info.fps = 15;
  hc::drivers::sim::Scene scene;
  ASSERT_TRUE(scene.init(sc, info, 3, err)) << err;
  for (int f = 0; f < 30; ++f) {
    int inside = 0;
    for (int s = 0; s < hc::drivers::sim::kMaxPeople; ++s)
      if (scene.person(s).active && hc::drivers::sim::zone_contains(scene.zone(0), scene.person(s).cog_cam)) ++inside;
    EXPECT_EQ(scene.zone_occupancy(0), inside);
    EXPECT_EQ(scene.zone_occupancy(1), 0);
    scene.step();
  }
  EXPECT_GT(scene.zone_occupancy(0), 10);
}

TEST(SimReplay, HeadcountSimWritesAReplayThatPlaysBackFrameExact) {
  const hc::test::TempDir tmp("hc_simtest_");
  const std::string out = tmp.file("rep");
  std::string scen = std::string(HC_SOURCE_DIR) + "/board/host-sim/scenarios/sparse.ini";
  std::vector<std::string> argv_s = {"sim", "--scenario", scen, "--out", out, "--frames", "4"};
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  ASSERT_EQ(hc::app::cmd_sim(static_cast<int>(argv.size()), argv.data()), 0);

  hc::drivers::ReplayCalib calib;
  std::string err;
  ASSERT_TRUE(hc::drivers::read_calib(out, calib, err)) << err;
  EXPECT_EQ(calib.info.width, 320);
  EXPECT_EQ(calib.info.height, 240);
  EXPECT_DOUBLE_EQ(calib.info.focal_px, 256.75);
  EXPECT_DOUBLE_EQ(calib.info.baseline_mm, 120);
  std::vector<hc::drivers::TruthTrack> tracks;
  ASSERT_TRUE(hc::drivers::read_truth_tracks(out, tracks, err)) << err;
  EXPECT_FALSE(tracks.empty());
  std::vector<hc::drivers::TruthEvent> events;
  ASSERT_TRUE(hc::drivers::read_truth_events(out, events, err)) << err;
  std::vector<hc::drivers::TruthZone> zones;
  ASSERT_TRUE(hc::drivers::read_truth_zones(out, zones, err)) << err;
  EXPECT_EQ(zones.size(), 4u * 2u);
  int w = 0, h = 0;
  std::vector<std::uint16_t> disp;
  ASSERT_TRUE(hc::drivers::read_truth_disparity(out, 3, w, h, disp, err)) << err;
  EXPECT_EQ(w, 320);
  std::vector<std::uint8_t> labels;
  ASSERT_TRUE(hc::drivers::read_truth_shadow(out, 3, w, h, labels, err)) << err;
  for (auto l : labels) ASSERT_TRUE(l == 0 || l == 50 || l == 255);

  // Render the same frames in memory and compare with what the replay camera plays back.
  hc::drivers::sim::Scenario sc;
  ASSERT_TRUE(hc::drivers::sim::load_scenario(scen, sc, err)) << err;
  struct NoClock final : hc::hal::Clock {
    std::uint64_t now_us() const override { return 0; }
    void sleep_us(std::uint64_t) override {}
    std::int32_t local_seconds_of_day() const override { return -1; }
  } clock;
  hc::drivers::sim::SimCamera sim(sc, calib.info, 0, false, clock);
  sim.set_paced(false);
  hc::drivers::ReplayCamera rep(out, false, false, hc::hal::PixelFormat::rgb8, clock);
  ASSERT_EQ(sim.open(), hc::hal::Status::ok);
  ASSERT_EQ(rep.open(), hc::hal::Status::ok) << rep.last_error();
  EXPECT_EQ(rep.frame_count(), 4u);
  const std::size_t n = 320u * 240u * 3u;
  std::vector<std::uint8_t> a(n), b(n), c(n), d(n);
  auto frame = [](std::vector<std::uint8_t>& l, std::vector<std::uint8_t>& r) {
    hc::hal::StereoFrame f;
    f.left = hc::hal::ImageBuffer{l.data(), static_cast<std::uint32_t>(l.size()), 320, 240, 960, hc::hal::PixelFormat::rgb8};
    f.right = f.left;
    f.right.data = r.data();
    return f;
  };
  hc::hal::StereoFrame fs = frame(a, b), fr = frame(c, d);
  for (std::uint32_t k = 0; k < 4; ++k) {
    ASSERT_EQ(sim.grab(fs, 100), hc::hal::Status::ok);
    ASSERT_EQ(rep.grab(fr, 100), hc::hal::Status::ok) << rep.last_error();
    EXPECT_EQ(fr.sequence, k);
    EXPECT_TRUE(a == c) << "left frame " << k;
    EXPECT_TRUE(b == d) << "right frame " << k;
  }
  EXPECT_EQ(rep.grab(fr, 100), hc::hal::Status::end_of_stream);
  // Loop mode starts again at frame 0.
  hc::drivers::ReplayCamera loop(out, false, true, hc::hal::PixelFormat::rgb8, clock);
  ASSERT_EQ(loop.open(), hc::hal::Status::ok);
  for (int k = 0; k < 5; ++k) ASSERT_EQ(loop.grab(fr, 100), hc::hal::Status::ok);
  EXPECT_EQ(loop.next_frame(), 1u);
  // A buffer too small is refused without writing.
  hc::hal::StereoFrame small = fr;
  small.right.capacity_bytes = 100;
  EXPECT_EQ(loop.grab(small, 100), hc::hal::Status::no_space);
  // Grey playback converts.
  hc::drivers::ReplayCamera grey(out, false, false, hc::hal::PixelFormat::gray8, clock);
  ASSERT_EQ(grey.open(), hc::hal::Status::ok);
  std::vector<std::uint8_t> g1(320 * 240), g2(320 * 240);
  hc::hal::StereoFrame fg;
  fg.left = hc::hal::ImageBuffer{g1.data(), static_cast<std::uint32_t>(g1.size()), 320, 240, 320, hc::hal::PixelFormat::gray8};
  fg.right = fg.left;
  fg.right.data = g2.data();
  ASSERT_EQ(grey.grab(fg, 100), hc::hal::Status::ok) << grey.last_error();
}

TEST(SimReplay, CalibRejectsNonFiniteNumbersAndAnFpsTooSmallToTime) {
  // NaN passed every check ("focal_px = nan" was accepted, "width = nan" cast to long), and a
  // tiny fps overflowed the frame time cast in ReplayCamera::grab (found by tests/fuzz/fuzz_replay.cpp).
  const std::string base = "width=8\nheight=8\nfocal_px=10\ncx=3.5\ncy=3.5\nbaseline_mm=120\n";
  hc::drivers::ReplayCalib calib;
  std::string err;
  for (const char* bad : {"focal_px=nan\n", "baseline_mm=inf\n", "cx=nan\n", "fps=nan\n", "fps=1e-300\n", "width=nan\n"}) {
    EXPECT_FALSE(hc::drivers::parse_calib_text(base + bad, "calib.ini", calib, err)) << bad;
    EXPECT_NE(err.find("calib.ini"), std::string::npos) << err;
  }
  for (const char* ok : {"fps=0\n", "fps=0.5\n", "fps=30\n"})
    EXPECT_TRUE(hc::drivers::parse_calib_text(base + ok, "calib.ini", calib, err)) << ok << err;
}

TEST(SimReplay, ReplayCameraReportsMissingOrBrokenDirectories) {
  struct NoClock final : hc::hal::Clock {
    std::uint64_t now_us() const override { return 0; }
    void sleep_us(std::uint64_t) override {}
    std::int32_t local_seconds_of_day() const override { return -1; }
  } clock;
  hc::drivers::ReplayCamera none("/nonexistent/dir", false, false, hc::hal::PixelFormat::rgb8, clock);
  EXPECT_NE(none.open(), hc::hal::Status::ok);
  EXPECT_FALSE(none.last_error().empty());
  const hc::test::TempDir tmp("hc_simtest_");
  const std::string dir = tmp.path();
  std::FILE* f = std::fopen((dir + "/calib.ini").c_str(), "w");
  std::fputs("width = 8\nheight = 8\nfocal_px = 10\ncx = 3.5\ncy = 3.5\n", f);  // no baseline_mm
  std::fclose(f);
  hc::drivers::ReplayCalib calib;
  std::string err;
  EXPECT_FALSE(hc::drivers::read_calib(dir, calib, err));
  EXPECT_NE(err.find("baseline_mm"), std::string::npos) << err;
  EXPECT_TRUE(hc::drivers::parse_calib_text("width=8\nheight=8\nfocal_px=10\ncx=3.5\ncy=3.5\nbaseline_mm=120\nbayer=RGGB\n",
                                            "x", calib, err))
      << err;
  EXPECT_EQ(calib.bayer, "RGGB");
}

TEST(SimReplay, BayerDemosaicKeepsFlatColoursFlat) {
  // A flat colour (R, G, B) = (200, 100, 50) mosaicked RGGB demosaics back to itself everywhere.
  std::vector<std::uint8_t> raw(16 * 12), rgb(16 * 12 * 3);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) {
      const char c = "RGGB"[(y & 1) * 2 + (x & 1)];
      raw[static_cast<std::size_t>(y * 16 + x)] = c == 'R' ? 200 : (c == 'G' ? 100 : 50);
    }
  hc::drivers::demosaic_bayer(raw.data(), 16, 12, "RGGB", hc::hal::PixelFormat::rgb8, rgb.data(), 48);
  for (std::size_t i = 0; i < 16 * 12; ++i) {
    ASSERT_EQ(rgb[3 * i], 200) << i;
    ASSERT_EQ(rgb[3 * i + 1], 100) << i;
    ASSERT_EQ(rgb[3 * i + 2], 50) << i;
  }
}

TEST(SimReplay, BayerDemosaicOfOnePixelWideOrHighFramesStaysInside) {
  // calib.ini allows width = 1 or height = 1; the 3x3 neighbourhood must stay inside the frame
  // (it read one pixel before and one row after the mosaic: found by tests/fuzz/fuzz_decode.cpp).
  // The frame is 0 between guard bytes of 255: any sample from outside shows in the output.
  for (const auto& [w, h] : {std::pair{1, 4}, std::pair{4, 1}, std::pair{1, 1}}) {
    const std::size_t n = static_cast<std::size_t>(w * h);
    std::vector<std::uint8_t> mem(3 * n + 8, 255), rgb(3 * n, 1), grey(n, 1);
    std::fill(mem.begin() + static_cast<std::ptrdiff_t>(n), mem.begin() + static_cast<std::ptrdiff_t>(2 * n), 0);
    const std::uint8_t* raw = mem.data() + n;
    for (const char* pattern : {"RGGB", "GBRG"}) {
      hc::drivers::demosaic_bayer(raw, w, h, pattern, hc::hal::PixelFormat::rgb8, rgb.data(), 3 * static_cast<std::size_t>(w));
      hc::drivers::demosaic_bayer(raw, w, h, pattern, hc::hal::PixelFormat::gray8, grey.data(), static_cast<std::size_t>(w));
      for (std::size_t i = 0; i < 3 * n; ++i) ASSERT_EQ(rgb[i], 0) << w << "x" << h << " " << pattern << " " << i;
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(grey[i], 0) << w << "x" << h << " " << pattern << " " << i;
    }
  }
}

}  // namespace
