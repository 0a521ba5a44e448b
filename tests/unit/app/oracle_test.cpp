// tests/unit/app/oracle_test.cpp — eval --oracle: truth people as candidates (visibility, geometry, noise) and the pipeline's candidate override.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "commands/oracle_candidates.hpp"
#include "firmware/pipeline.hpp"
#include "support/temp_dir.hpp"

namespace hc::app {
namespace {

constexpr int kW = 160, kH = 120;
constexpr double kFocal = 200, kBase = 120;

// A truth row for a person standing at (x, y, z) mm, their box kBoxW x kBoxH px around the centre.
constexpr int kBoxW = 10, kBoxH = 30;
drivers::TruthTrack person(int id, double x, double y, double z) {
  drivers::TruthTrack t;
  t.id = id;
  t.x_mm = x;
  t.y_mm = y;
  t.z_mm = z;
  t.u = kW / 2.0 + kFocal * x / z;
  t.v = kH / 2.0 + kFocal * y / z;
  t.bbox_x = static_cast<int>(t.u) - kBoxW / 2;
  t.bbox_y = static_cast<int>(t.v) - kBoxH / 2;
  t.bbox_w = kBoxW;
  t.bbox_h = kBoxH;
  return t;
}

// Paints `share` of a person's box (its top rows) with their id.
void paint(std::vector<std::uint16_t>& ids, const drivers::TruthTrack& t, double share) {
  const int rows = static_cast<int>(std::lround(share * t.bbox_h));
  for (int y = t.bbox_y; y < t.bbox_y + rows; ++y)
    for (int x = t.bbox_x; x < t.bbox_x + t.bbox_w; ++x)
      if (x >= 0 && x < kW && y >= 0 && y < kH) ids[static_cast<std::size_t>(y) * kW + x] = static_cast<std::uint16_t>(t.id);
}

fw::StereoGeometry geo() { return fw::StereoGeometry::make(kBase, kFocal, kW / 2.0, kH / 2.0); }

TEST(EvalOracle, OnlyPeopleInViewWithEnoughOfTheirBoxShowingAreCandidates) {
  const drivers::TruthTrack a = person(1, 300, 200, 6000), hidden = person(2, -500, 200, 7000),
                            outside = person(3, 5000, 200, 4000);  // u = 330: right of the image
  ASSERT_GE(outside.u, kW);
  std::vector<std::uint16_t> ids(static_cast<std::size_t>(kW) * kH, 0);
  paint(ids, a, 1.0);
  paint(ids, hidden, 0.10);  // under the 15 % rule
  const std::vector<const drivers::TruthTrack*> people{&a, &hidden, &outside};
  fw::Measurement m[8];
  const int n = oracle_candidates(people, &ids, kW, kH, geo(), kFocal, kBase, OracleParams{}, 7, m, 8);
  ASSERT_EQ(n, 1);
  // With no noise the candidate is the person: Eqs. (2)-(3) give back their position to a few mm.
  EXPECT_NEAR(m[0].x_mm, 300, 3);
  EXPECT_NEAR(m[0].y_mm, 200, 3);
  EXPECT_NEAR(m[0].z_mm, 6000, 3);
  EXPECT_NEAR(m[0].d_q8 / 256.0, kBase * kFocal / 6000, 1.0 / 256);
  EXPECT_EQ(m[0].n_px, kBoxW * kBoxH);
  EXPECT_EQ(m[0].min_u, a.bbox_x);
  EXPECT_EQ(m[0].max_v, a.bbox_y + kBoxH - 1);
  EXPECT_NEAR(m[0].width_mm, kBoxW * 6000 / kFocal, 10);
  EXPECT_FALSE(m[0].has_colour);

  // 20 % shown passes the rule; without truth/ids everyone in view is a candidate.
  paint(ids, hidden, 0.20);
  EXPECT_EQ(oracle_candidates(people, &ids, kW, kH, geo(), kFocal, kBase, OracleParams{}, 7, m, 8), 2);
  EXPECT_EQ(oracle_candidates(people, nullptr, kW, kH, geo(), kFocal, kBase, OracleParams{}, 7, m, 8), 2);
  // Capacity is respected.
  EXPECT_EQ(oracle_candidates(people, nullptr, kW, kH, geo(), kFocal, kBase, OracleParams{}, 7, m, 1), 1);
}

TEST(EvalOracle, NoiseIsRepeatableAndHasTheStatedSpread) {
  const drivers::TruthTrack a = person(4, 0, 0, 8000);
  const std::vector<const drivers::TruthTrack*> people{&a};
  OracleParams op;
  op.sigma_d_px = 0.1;
  op.sigma_uv_px = 0.5;
  const double d_true = kBase * kFocal / 8000;
  double sum = 0, sum2 = 0, sum_u2 = 0;
  const int frames = 4000;
  for (int f = 0; f < frames; ++f) {
    fw::Measurement m1[1], m2[1];
    ASSERT_EQ(oracle_candidates(people, nullptr, kW, kH, geo(), kFocal, kBase, op, static_cast<std::uint32_t>(f), m1, 1), 1);
    ASSERT_EQ(oracle_candidates(people, nullptr, kW, kH, geo(), kFocal, kBase, op, static_cast<std::uint32_t>(f), m2, 1), 1);
    ASSERT_EQ(m1[0].d_q8, m2[0].d_q8);  // the same (seed, frame, person): the same draw
    ASSERT_EQ(m1[0].u_q4, m2[0].u_q4);
    const double e = m1[0].d_q8 / 256.0 - d_true, eu = m1[0].u_q4 / 16.0 - a.u;
    sum += e;
    sum2 += e * e;
    sum_u2 += eu * eu;
  }
  const double mean = sum / frames, sd = std::sqrt(sum2 / frames - mean * mean), sd_u = std::sqrt(sum_u2 / frames);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sd, 0.1, 0.01);
  EXPECT_NEAR(sd_u, 0.5, 0.05);
  // Another seed draws differently.
  OracleParams other = op;
  other.seed = 2;
  fw::Measurement m1[1], m2[1];
  int differ = 0;
  for (int f = 0; f < 20; ++f) {
    oracle_candidates(people, nullptr, kW, kH, geo(), kFocal, kBase, op, static_cast<std::uint32_t>(f), m1, 1);
    oracle_candidates(people, nullptr, kW, kH, geo(), kFocal, kBase, other, static_cast<std::uint32_t>(f), m2, 1);
    differ += m1[0].d_q8 != m2[0].d_q8;
  }
  EXPECT_GE(differ, 15);
}

TEST(EvalOracle, ArgumentIsOneOrTwoNonNegativeNumbers) {
  OracleParams op;
  EXPECT_TRUE(parse_oracle_arg("0", op));
  EXPECT_EQ(op.sigma_d_px, 0);
  EXPECT_TRUE(parse_oracle_arg("0.06,0.5", op));
  EXPECT_DOUBLE_EQ(op.sigma_d_px, 0.06);
  EXPECT_DOUBLE_EQ(op.sigma_uv_px, 0.5);
  for (const char* bad : {"", "x", "-0.1", "0.1,", "0.1,abc", "0.1,-1", "0.1x", "nan", "inf"}) {
    OracleParams o;
    EXPECT_FALSE(parse_oracle_arg(bad, o)) << bad;
  }
}

// A truth file with a box no image can hold is refused with its file and line, and the oracle with it.
TEST(EvalOracle, ABrokenTruthBoxIsAnErrorWithFileAndLine) {
  const hc::test::TempDir tmp("hc_oracle_");
  const std::string dir = tmp.path();
  std::filesystem::create_directories(dir + "/truth");
  const auto write = [&](const char* row) {
    std::FILE* f = std::fopen((dir + "/truth/tracks.csv").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "%s\n%s\n", drivers::kTracksHeader, row);
    std::fclose(f);
  };
  std::vector<drivers::TruthTrack> rows;
  std::string err;
  write("0,1,0,0,5000,80,60,75,45,10,30");
  EXPECT_TRUE(drivers::read_truth_tracks(dir, rows, err)) << err;
  for (const char* bad : {"0,1,0,0,5000,80,60,75,45,99999999999,30", "0,1,0,0,5000,80,60,-2147483640,45,10,30",
                          "0,-3,0,0,5000,80,60,75,45,10,30", "0,1,0,0,5000,80,60,75,45,10,-1"}) {
    write(bad);
    err.clear();
    EXPECT_FALSE(drivers::read_truth_tracks(dir, rows, err)) << bad;
    EXPECT_NE(err.find("tracks.csv:2"), std::string::npos) << err;
    EXPECT_NE(err.find("out of range"), std::string::npos) << err;
    ReplayOptions o;
    o.dir = dir;
    err.clear();
    EXPECT_FALSE(use_oracle_candidates(o, OracleParams{}, err));
    EXPECT_FALSE(o.candidates) << "no candidate source on a refused truth";
  }
}

// A grey-image pipeline of the camera above, and its blank frame.
fw::PipelineConfig blank_config() {
  fw::PipelineConfig c;
  c.width = kW;
  c.height = kH;
  c.channels = 1;
  c.focal_px = kFocal;
  c.cx_px = kW / 2.0;
  c.cy_px = kH / 2.0;
  c.baseline_mm = kBase;
  c.fps = 30;
  c.max_disparity = 32;
  return c;
}

// The pipeline takes the given candidates in place of its own: on blank frames (no vision
// candidate at all) a person walking toward the camera is tracked and confirmed from them.
TEST(EvalOracle, ThePipelineTracksOverriddenCandidatesOnFramesWithNothingInThem) {
  const fw::PipelineConfig c = blank_config();
  auto pipe = std::make_unique<fw::Pipeline>();
  ASSERT_EQ(pipe->init(c), fw::PipelineStatus::ok);
  std::vector<std::uint8_t> grey(static_cast<std::size_t>(kW) * kH, 128);
  const fw::FrameIn in{{grey.data(), kW, kH, kW, 1}, {grey.data(), kW, kH, kW, 1}, 0};
  auto out = std::make_unique<fw::PipelineOutput>();
  int learning = 0;
  for (;; ++learning) {  // the backgrounds learn first, as without the override
    pipe->step(in, *out);
    if (!out->background_learning) break;
    ASSERT_LT(learning, 1000);
  }
  EXPECT_EQ(out->people_tracked, 0);
  const fw::StereoGeometry g = geo();
  int confirmed_at = -1;
  for (int f = 0; f < 20; ++f) {
    const drivers::TruthTrack p = person(1, 200, 300, 6000 - 30.0 * f);
    const std::vector<const drivers::TruthTrack*> people{&p};
    fw::Measurement m[1];
    ASSERT_EQ(oracle_candidates(people, nullptr, kW, kH, g, kFocal, kBase, OracleParams{}, static_cast<std::uint32_t>(f), m, 1), 1);
    pipe->override_measurements(m, 1);
    pipe->step(in, *out);
    fw::Measurement const* seen = nullptr;
    ASSERT_EQ(pipe->measurements(&seen), 1);
    EXPECT_EQ(seen[0].z_mm, m[0].z_mm);
    if (confirmed_at < 0 && out->people_tracked == 1) confirmed_at = f;
  }
  EXPECT_EQ(confirmed_at, c.track.birth_hits - 1);
  ASSERT_EQ(out->people_tracked, 1);
  EXPECT_NEAR(out->tracks[0].pos.z_mm, 6000 - 30.0 * 19, 60);
  // The override lasts one frame: the next step is the vision front end's again (nothing in view).
  pipe->step(in, *out);
  fw::Measurement const* seen = nullptr;
  EXPECT_EQ(pipe->measurements(&seen), 0);
  // More candidates than the table holds: the rest are dropped and counted.
  const drivers::TruthTrack q = person(9, -300, 300, 5000);
  fw::Measurement one[1];
  ASSERT_EQ(oracle_candidates({&q}, nullptr, kW, kH, g, kFocal, kBase, OracleParams{}, 0, one, 1), 1);
  std::vector<fw::Measurement> many(hc::cap::kMaxMeasurements + 3, one[0]);
  pipe->override_measurements(many.data(), static_cast<int>(many.size()));
  pipe->step(in, *out);
  EXPECT_EQ(pipe->measurements(&seen), hc::cap::kMaxMeasurements);
  EXPECT_EQ(out->dropped_measurements, 3u);
}

// vision.count.margin_mm: the counter's band is the line's hysteresis plus the margin. A person who
// walks across a line and stops 330 mm past it (just beyond the 300 mm band: the truth counts them)
// is counted without the margin; with 50 mm they are counted only once they walk on, and then once.
// (They slow down across the line: the filter's overshoot on stopping stays under the margin.)
// Returns the "in" crossings counted after standing there, and after walking on.
std::pair<int, int> ins_standing_then_walking_on(int margin_mm) {
  fw::PipelineConfig c = blank_config();
  c.count_margin_mm = margin_mm;
  c.n_lines = 1;
  std::strcpy(c.lines[0].name, "door");
  c.lines[0].p0 = {-1000, 300, 5000};
  c.lines[0].p1 = {1000, 300, 5000};
  c.lines[0].in_side = {0, 300, 4000};  // s = 5000 - z: "in" is toward the camera
  auto pipe = std::make_unique<fw::Pipeline>();
  EXPECT_EQ(pipe->init(c), fw::PipelineStatus::ok);
  std::vector<std::uint8_t> grey(static_cast<std::size_t>(kW) * kH, 128);
  const fw::FrameIn in{{grey.data(), kW, kH, kW, 1}, {grey.data(), kW, kH, kW, 1}, 0};
  auto out = std::make_unique<fw::PipelineOutput>();
  for (int f = 0; f < 1000 && (f == 0 || out->background_learning); ++f) pipe->step(in, *out);
  const fw::StereoGeometry g = geo();
  int ins = 0;
  const auto at = [&](double z, int f) {
    const drivers::TruthTrack p = person(1, 0, 300, z);
    fw::Measurement m[1];
    EXPECT_EQ(oracle_candidates({&p}, nullptr, kW, kH, g, kFocal, kBase, OracleParams{}, static_cast<std::uint32_t>(f), m, 1), 1);
    pipe->override_measurements(m, 1);
    pipe->step(in, *out);
    for (int e = 0; e < out->n_events; ++e) ins += out->events[e].direction == fw::Direction::in;
  };
  int f = 0;
  for (double z = 6500; z > 5000; z -= 30) at(z, f++);  // to the line
  for (double z = 5000; z > 4670; z -= 5) at(z, f++);   // slowing across it, to 330 mm past it
  for (int k = 0; k < 60; ++k) at(4670, f++);           // and stands there
  const int standing = ins;
  for (double z = 4670; z > 3800; z -= 30) at(z, f++);  // walks on
  return {standing, ins};
}

TEST(EvalOracle, TheCountMarginWaitsForSomeoneStandingJustPastTheBand) {
  EXPECT_EQ(ins_standing_then_walking_on(0), std::make_pair(1, 1));
  EXPECT_EQ(ins_standing_then_walking_on(50), std::make_pair(0, 1));
  fw::PipelineConfig c = blank_config();
  c.count_margin_mm = -1;
  EXPECT_EQ(std::make_unique<fw::Pipeline>()->init(c), fw::PipelineStatus::bad_parameter);
}

// A person unseen for a while (no candidate: hidden) keeps their track, which stays in the people
// tracked and counts, but its position is published only for report_misses frames.
TEST(EvalOracle, ATrackUnseenForLongerThanReportMissesIsTrackedButNotReported) {
  const fw::PipelineConfig c = blank_config();
  ASSERT_EQ(c.report_misses, 5);
  auto pipe = std::make_unique<fw::Pipeline>();
  ASSERT_EQ(pipe->init(c), fw::PipelineStatus::ok);
  std::vector<std::uint8_t> grey(static_cast<std::size_t>(kW) * kH, 128);
  const fw::FrameIn in{{grey.data(), kW, kH, kW, 1}, {grey.data(), kW, kH, kW, 1}, 0};
  auto out = std::make_unique<fw::PipelineOutput>();
  for (int f = 0; f < 1000; ++f) {
    pipe->step(in, *out);
    if (!out->background_learning) break;
  }
  ASSERT_FALSE(out->background_learning);
  const fw::StereoGeometry g = geo();
  const auto seen = [&](int f) {  // the person walks toward the camera, 30 mm a frame
    const drivers::TruthTrack p = person(1, 200, 300, 6000 - 30.0 * f);
    fw::Measurement m[1];
    ASSERT_EQ(oracle_candidates({&p}, nullptr, kW, kH, g, kFocal, kBase, OracleParams{}, static_cast<std::uint32_t>(f), m, 1), 1);
    pipe->override_measurements(m, 1);
    pipe->step(in, *out);
  };
  const auto reported = [&]() {
    int n = 0;
    for (int i = 0; i < out->n_tracks; ++i) n += out->tracks[i].reported;
    return n;
  };
  int f = 0;
  for (; f < 10; ++f) seen(f);
  ASSERT_EQ(out->people_tracked, 1);
  ASSERT_EQ(reported(), 1);
  const std::uint32_t id = out->tracks[0].id;
  for (int miss = 1; miss <= 8; ++f, ++miss) {  // hidden: no candidate at all
    fw::Measurement none[1];
    pipe->override_measurements(none, 0);
    pipe->step(in, *out);
    ASSERT_EQ(out->people_tracked, 1) << "still tracked after " << miss << " frames unseen";
    ASSERT_EQ(out->n_tracks, 1);
    EXPECT_EQ(out->tracks[0].misses, miss);
    EXPECT_EQ(out->tracks[0].reported, miss <= 5) << miss << " frames unseen";
  }
  seen(f);  // seen again where they walked on to: the same track, reported again
  ASSERT_EQ(reported(), 1);
  EXPECT_EQ(out->tracks[0].id, id);
  EXPECT_EQ(out->tracks[0].misses, 0);
}

}  // namespace
}  // namespace hc::app
