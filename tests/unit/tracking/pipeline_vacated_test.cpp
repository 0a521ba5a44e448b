// tests/unit/tracking/pipeline_vacated_test.cpp — through the whole pipeline: a place left by
// something learned into the background is taken back into it; something standing still is not.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "firmware/pipeline.hpp"
#include "grey_rig_config.hpp"

namespace hc::fw {
namespace {

// A wall at disparity 8. While the background learns, an object (a person standing there) covers
// x 20..109, y 30..89 at disparity 16. When it has gone, the wall shows through, behind what was
// learned, and below row 82 a strip of floor at disparity 17 (where the feet stood: about the
// learned object's own depth, so the depth test keeps it, as it keeps the matcher's noise there).
constexpr int kW = 160, kH = 120, kWallD = 8, kObjD = 16, kFloorD = 17;
constexpr int kObjX0 = 20, kObjX1 = 110, kObjY0 = 30, kObjY1 = 90, kFloorY0 = 82;

struct Rig {
  std::vector<std::uint8_t> wall = std::vector<std::uint8_t>((kW + 64) * kH), obj = wall, floor = wall;
  std::vector<std::uint8_t> l = std::vector<std::uint8_t>(kW * kH), r = l;
  Rig() {
    std::mt19937 rng(7);
    for (auto* t : {&wall, &obj, &floor})
      for (auto& v : *t) v = static_cast<std::uint8_t>(40 + rng() % 180);
  }
  // What the scene shows at image column x (disparity d: the right image shows it at x - d).
  enum class Scene { learned, vacated, standing };
  void frame(Scene s) {
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const auto T = [&](const std::vector<std::uint8_t>& t, int wx) { return t[y * (kW + 64) + wx]; };
        l[y * kW + x] = T(wall, x);
        r[y * kW + x] = T(wall, x + kWallD);
        const bool rows = y >= kObjY0 && y < kObjY1;
        if (rows && (s == Scene::learned || s == Scene::standing)) {
          if (x >= kObjX0 && x < kObjX1) l[y * kW + x] = T(obj, x);
          if (x + kObjD >= kObjX0 && x + kObjD < kObjX1) r[y * kW + x] = T(obj, x + kObjD);
        }
        if (s == Scene::vacated && y >= kFloorY0 && y < kObjY1) {
          if (x >= kObjX0 && x < kObjX1) l[y * kW + x] = T(floor, x);
          if (x + kFloorD >= kObjX0 && x + kFloorD < kObjX1) r[y * kW + x] = T(floor, x + kFloorD);
        }
      }
  }
  FrameIn in() const { return {{l.data(), kW, kH, kW, 1}, {r.data(), kW, kH, kW, 1}, 0}; }
};

PipelineConfig config(bool vacated) {
  PipelineConfig c = test::grey_rig_config(kW, kH);
  c.ghost.vacated_max_kept_pct = vacated ? kVacatedMaxKeptPctOn : 0;  // off by default
  return c;
}

// Foreground pixels of the left labels in the object's box.
int foreground_in_place(const Pipeline& p) {
  const ImageView<const std::uint8_t> m = p.labels_left();  // 255 foreground
  int n = 0;
  for (int y = kObjY0; y < kObjY1; ++y)
    for (int x = kObjX0; x < kObjX1; ++x) n += m.at(x, y) == 255;
  return n;
}

TEST(PipelineVacated, APlaceLeftBySomethingLearnedIsTakenBackIntoTheBackground) {
  for (const bool on : {true, false}) {
    Rig rig;
    auto p = std::make_unique<Pipeline>();
    ASSERT_EQ(p->init(config(on)), PipelineStatus::ok);
    auto out = std::make_unique<PipelineOutput>();
    rig.frame(Rig::Scene::learned);
    for (int i = 0; i < 70; ++i) p->step(rig.in(), *out);
    ASSERT_FALSE(out->background_learning);
    ASSERT_TRUE(p->background_disparity_q4().valid());
    EXPECT_NEAR(p->background_disparity_q4().at(60, 50), kObjD * 16, 16) << "the object was learned, with its depth";
    rig.frame(Rig::Scene::vacated);
    int frames_with_region = 0, last_with_region = -1;
    for (int i = 0; i < 60; ++i) {
      p->step(rig.in(), *out);
      if (p->diagnostics().regions > 0) ++frames_with_region, last_with_region = i;
    }
    if (on) {
      EXPECT_GE(p->diagnostics().vacated_places, 1u);
      EXPECT_LE(last_with_region, 12) << "gone after vision.ghost.frames at the place (8), and a few to spare";
      EXPECT_LT(foreground_in_place(*p), (kObjX1 - kObjX0) * (kObjY1 - kObjY0) / 20)
          << "the place is background again, not foreground waiting for the slow rate";
      EXPECT_NEAR(p->background_disparity_q4().at(60, 50), kWallD * 16, 16) << "and its depth matched again: the wall";
    } else {
      EXPECT_EQ(p->diagnostics().vacated_places, 0u);
      EXPECT_EQ(frames_with_region, 60) << "without the test the floor strip is a region on every frame";
      EXPECT_GT(foreground_in_place(*p), (kObjX1 - kObjX0) * (kObjY1 - kObjY0) / 2);
    }
  }
}

TEST(PipelineVacated, SomethingStandingStillInFrontIsNotAVacatedPlace) {
  Rig rig;
  auto p = std::make_unique<Pipeline>();
  ASSERT_EQ(p->init(config(true)), PipelineStatus::ok);
  auto out = std::make_unique<PipelineOutput>();
  rig.frame(Rig::Scene::vacated);  // the background learns the wall and the floor strip
  for (int i = 0; i < 70; ++i) p->step(rig.in(), *out);
  ASSERT_FALSE(out->background_learning);
  rig.frame(Rig::Scene::standing);  // then the object comes and stays
  int frames_with_region = 0;
  for (int i = 0; i < 60; ++i) {
    p->step(rig.in(), *out);
    frames_with_region += p->diagnostics().regions > 0;
  }
  EXPECT_EQ(p->diagnostics().vacated_places, 0u);
  EXPECT_EQ(p->diagnostics().ghost_regions, 0u);
  EXPECT_EQ(frames_with_region, 60);
  EXPECT_GT(foreground_in_place(*p), (kObjX1 - kObjX0) * (kObjY1 - kObjY0) / 2) << "still foreground";
}

}  // namespace
}  // namespace hc::fw
