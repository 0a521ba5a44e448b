// tests/unit/app/miss_breakdown_test.cpp — eval's classification of misses and false positives, one case per class.
#include <gtest/gtest.h>

#include "commands/miss_breakdown.hpp"

namespace hc::app {
namespace {

// People along x at z = 5 m unless given; tracks and candidates likewise.
MotPoint at(double x_mm, double z_mm = 5000) { return {0, x_mm, 0, z_mm}; }

struct Frame {
  std::vector<MotPoint> truth, hyp, cand;
  std::vector<int> r2c;            // per person
  std::vector<double> visible;     // per person, -1 unknown
  std::vector<unsigned char> scored;  // per track
  MissBreakdown run(double far_z_mm = 0) {
    bool care[16];
    for (bool& c : care) c = true;
    if (scored.empty()) scored.assign(hyp.size(), 1);
    BreakdownInputs in;
    in.truth = truth.data();
    in.care = care;
    in.row_to_hyp = r2c.data();
    in.visible_share = visible.empty() ? nullptr : visible.data();
    in.n = static_cast<int>(truth.size());
    in.hyp = hyp.data();
    in.hyp_scored = scored.data();
    in.m = static_cast<int>(hyp.size());
    in.candidates = &cand;
    in.match_mm = 500;
    in.far_z_mm = far_z_mm;
    MissBreakdown b;
    add_frame_breakdown(in, b);
    return b;
  }
};

TEST(EvalBreakdown, EachMissFallsInOneClass) {
  Frame f;
  // 0: matched; 1: hidden; 2: no candidate; 3: no candidate, far; 4: candidate, the near track
  // belongs to 0 (700 mm from 0's track); 5: candidate and an unmatched track 800 mm off;
  // 6: candidate, no track within 1 m; 7: the nearest candidate 700 mm off; 8: likewise, far.
  f.truth = {at(0), at(10000), at(20000), at(30000, 20000), at(700), at(40000), at(50000), at(60000), at(70000, 20000)};
  f.visible = {0.6, 0.05, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6};
  f.hyp = {at(0), at(40800)};
  f.r2c = {0, -1, -1, -1, -1, -1, -1, -1, -1};
  f.cand = {at(0), at(10000), at(700), at(40000), at(50000), at(60700), at(70700, 20000)};
  const MissBreakdown b = f.run(15000);
  EXPECT_EQ(b.hidden, 1);
  EXPECT_EQ(b.no_detection, 1);
  EXPECT_EQ(b.no_detection_far, 1);
  EXPECT_EQ(b.candidate_off, 1);
  EXPECT_EQ(b.candidate_off_far, 1);
  EXPECT_EQ(b.neighbours_track, 1);
  EXPECT_EQ(b.track_off, 1);
  EXPECT_EQ(b.no_track, 1);
  // The unmatched track 800 mm from person 5 is that person's offset track.
  EXPECT_EQ(b.fp_offset, 1);
  EXPECT_EQ(b.fp_duplicate + b.fp_ghost, 0);
}

TEST(EvalBreakdown, FalsePositivesAreOffsetDuplicateOrGhost) {
  Frame f;
  f.truth = {at(0), at(5000)};
  f.r2c = {0, -1};
  f.hyp = {at(0), at(600), at(5900), at(20000), at(30000)};
  f.scored = {1, 1, 1, 1, 0};  // the last is beyond the rated range: not scored
  const MissBreakdown b = f.run();
  EXPECT_EQ(b.fp_duplicate, 1);  // 600 mm from person 0, who has track 0
  EXPECT_EQ(b.fp_offset, 1);     // 900 mm from person 1, who has none
  EXPECT_EQ(b.fp_ghost, 1);      // 15 m from anyone
  EXPECT_EQ(b.no_detection, 1);  // person 1: no candidates at all in this frame
}

TEST(EvalBreakdown, UnknownVisibilityIsNeverHidden) {
  Frame f;
  f.truth = {at(0)};
  f.r2c = {-1};
  f.visible = {-1.0};
  EXPECT_EQ(f.run().hidden, 0);
  EXPECT_EQ(f.run().no_detection, 1);
}

}  // namespace
}  // namespace hc::app
