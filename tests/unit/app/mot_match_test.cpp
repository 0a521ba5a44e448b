// tests/unit/app/mot_match_test.cpp — eval's CLEAR-MOT matching: kept pairs, optimal rest, ID switches.
#include <gtest/gtest.h>

#include "commands/mot_match.hpp"

namespace hc::app {
namespace {

int match1(MotMatcher& m, std::vector<MotPoint> truth, std::vector<MotPoint> hyp, std::vector<int>* out = nullptr) {
  int n = static_cast<int>(truth.size()), k = static_cast<int>(hyp.size());
  bool care[MotMatcher::kMaxRows];
  for (int i = 0; i < n; ++i) care[i] = true;
  int r2c[MotMatcher::kMaxRows];
  EXPECT_TRUE(m.match(truth.data(), care, n, hyp.data(), k, r2c));
  int matched = 0;
  for (int i = 0; i < n; ++i) matched += r2c[i] >= 0;
  if (out) out->assign(r2c, r2c + n);
  return matched;
}

TEST(MotMatch, ATrackBetweenTwoPeopleStaysWithTheOneItMatchedFirst) {
  // Two people 400 mm apart, one track wobbling between them, nearer to each in turn. A per-frame
  // optimal matching would hand the track from one to the other every frame (a switch each time).
  MotMatcher m(500);
  std::vector<int> r;
  for (int f = 0; f < 20; ++f) {
    const double x = f % 2 ? 250 : 150;  // nearer to person 2 on odd frames
    ASSERT_EQ(match1(m, {{1, 0, 0, 5000}, {2, 400, 0, 5000}}, {{7, x, 0, 5000}}, &r), 1);
    EXPECT_EQ(r[0], 0) << "frame " << f;
    EXPECT_EQ(r[1], -1) << "frame " << f;
  }
  EXPECT_EQ(m.id_switches(), 0);
}

TEST(MotMatch, AKeptPairBreaksWhenTheTrackGoesOutOfReach) {
  MotMatcher m(500);
  std::vector<int> r;
  match1(m, {{1, 0, 0, 5000}}, {{7, 100, 0, 5000}, {8, 900, 0, 5000}}, &r);
  EXPECT_EQ(r[0], 0);
  match1(m, {{1, 0, 0, 5000}}, {{7, 700, 0, 5000}, {8, 200, 0, 5000}}, &r);  // 7 drifted 700 mm off
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(m.id_switches(), 1);
  match1(m, {{1, 0, 0, 5000}}, {{7, 100, 0, 5000}, {8, 200, 0, 5000}}, &r);  // now kept with 8
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(m.id_switches(), 1);
}

TEST(MotMatch, TwoTracksThatSwapPeopleCountTwoSwitches) {
  MotMatcher m(500);
  match1(m, {{1, 0, 0, 5000}, {2, 2000, 0, 5000}}, {{7, 0, 0, 5000}, {8, 2000, 0, 5000}});
  match1(m, {{1, 0, 0, 5000}, {2, 2000, 0, 5000}}, {{8, 0, 0, 5000}, {7, 2000, 0, 5000}});
  EXPECT_EQ(m.id_switches(), 2);
}

TEST(MotMatch, TheRestIsMatchedByMinimumTotalDistanceNotGreedily) {
  // Greedy would give person 1 the nearest track (at 300) and leave person 2 with none in reach.
  MotMatcher m(500);
  std::vector<int> r;
  EXPECT_EQ(match1(m, {{1, 0, 0, 5000}, {2, 700, 0, 5000}}, {{7, 300, 0, 5000}, {8, -200, 0, 5000}}, &r), 2);
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(r[1], 0);
}

TEST(MotMatch, DontCarePeopleNeverCountASwitch) {
  MotMatcher m(500);
  MotPoint t[1] = {{1, 0, 0, 5000}};
  bool care[1] = {false};
  int r2c[1];
  for (int f = 0; f < 4; ++f) {
    MotPoint h[1] = {{static_cast<std::int64_t>(10 + f), 0, 0, 5000}};
    int n = 1, k = 1;
    ASSERT_TRUE(m.match(t, care, n, h, k, r2c));
    EXPECT_EQ(r2c[0], 0);
  }
  EXPECT_EQ(m.id_switches(), 0);
}

TEST(MotMatch, MoreThanCapacityIsCutAndReported) {
  MotMatcher m(500);
  std::vector<MotPoint> t(MotMatcher::kMaxRows + 5), h(10);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = {static_cast<std::int64_t>(i), 1000.0 * i, 0, 5000};
  for (std::size_t j = 0; j < h.size(); ++j) h[j] = {static_cast<std::int64_t>(j), 1000.0 * j, 0, 5000};
  bool care_b[MotMatcher::kMaxRows];
  for (int i = 0; i < MotMatcher::kMaxRows; ++i) care_b[i] = true;
  int n = static_cast<int>(t.size()), k = static_cast<int>(h.size());
  int r2c[MotMatcher::kMaxRows];
  EXPECT_FALSE(m.match(t.data(), care_b, n, h.data(), k, r2c));
  EXPECT_EQ(n, MotMatcher::kMaxRows);
  EXPECT_EQ(k, 10);  // room for these ten beside the 128 people
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r2c[i], i);
}

}  // namespace
}  // namespace hc::app
