// tests/unit/tracking/pipeline_bg_depth_test.cpp — through the whole pipeline: a shadow the shadow
// detector missed lies on the background surface and is dropped; a person standing in front is kept.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "firmware/pipeline.hpp"
#include "grey_rig_config.hpp"

namespace hc::fw {
namespace {

constexpr int kW = 160, kH = 120, kBgD = 8, kObjD = 16;

struct Rig {
  std::vector<std::uint8_t> tex = std::vector<std::uint8_t>((kW + 64) * kH), obj = tex;
  std::vector<std::uint8_t> l = std::vector<std::uint8_t>(kW * kH), r = l;
  Rig() {
    std::mt19937 rng(5);
    for (auto& v : tex) v = static_cast<std::uint8_t>(40 + rng() % 180);
    for (auto& v : obj) v = static_cast<std::uint8_t>(40 + rng() % 180);
  }
  // Background at disparity 8; optionally an object at 16 (x 40..69) and a shadow on the floor
  // (x 100..139, half as bright, on the same surface in both images).
  void frame(bool object, bool shadow) {
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const auto T = [&](int wx) { return tex[y * (kW + 64) + wx]; };
        const bool in_shadow_l = shadow && y >= 30 && y < 90 && x >= 100 && x < 140;
        const bool in_shadow_r = shadow && y >= 30 && y < 90 && x + kBgD >= 100 && x + kBgD < 140;
        l[y * kW + x] = static_cast<std::uint8_t>(T(x) / (in_shadow_l ? 2 : 1));
        r[y * kW + x] = static_cast<std::uint8_t>(T(x + kBgD) / (in_shadow_r ? 2 : 1));
        if (object && y >= 30 && y < 90) {
          if (x >= 40 && x < 70) l[y * kW + x] = obj[y * (kW + 64) + x];
          if (x + kObjD >= 40 && x + kObjD < 70) r[y * kW + x] = obj[y * (kW + 64) + x + kObjD];
        }
      }
  }
  FrameIn in() const { return {{l.data(), kW, kH, kW, 1}, {r.data(), kW, kH, kW, 1}, 0}; }
};

PipelineConfig config(bool bg_depth) {
  PipelineConfig c = test::grey_rig_config(kW, kH);  // shadow detection off: the shadow is left to the depth test
  c.bg_depth.enabled = bg_depth;
  return c;
}

// Share of pixels in [x0, x1) x [30, 90) with a disparity, and of those, how many are near want_q4.
void coverage(const Pipeline& p, int x0, int x1, int want_q4, double& with_d, double& near_want) {
  const ImageView<const std::uint16_t> d = p.disparity_q4();
  int n = 0, got = 0, near = 0;
  for (int y = 30; y < 90; ++y)
    for (int x = x0; x < x1; ++x) {
      ++n;
      if (d.at(x, y) == 0) continue;
      ++got;
      near += std::abs(d.at(x, y) - want_q4) <= 16;
    }
  with_d = static_cast<double>(got) / n;
  near_want = got ? static_cast<double>(near) / got : 0;
}

TEST(PipelineBgDepth, ShadowOnTheFloorDroppedPersonInFrontKept) {
  for (const bool on : {true, false}) {
    Rig rig;
    auto p = std::make_unique<Pipeline>();
    ASSERT_EQ(p->init(config(on)), PipelineStatus::ok);
    auto out = std::make_unique<PipelineOutput>();
    rig.frame(false, false);
    for (int i = 0; i < 70; ++i) p->step(rig.in(), *out);
    ASSERT_FALSE(out->background_learning);
    rig.frame(true, true);
    p->step(rig.in(), *out);
    double obj_d = 0, obj_near = 0, sh_d = 0, sh_near = 0;
    coverage(*p, 44, 66, kObjD * 16, obj_d, obj_near);
    coverage(*p, 104, 136, kBgD * 16, sh_d, sh_near);
    EXPECT_GT(obj_d, 0.6) << "bg_depth " << on << ": the object keeps its disparities";
    EXPECT_GT(obj_near, 0.9);
    if (on) {
      EXPECT_LT(sh_d, 0.05) << "the shadow's disparities are the floor's: dropped";
      EXPECT_GT(p->diagnostics().bg_depth_dropped_px, 40u * 60u / 2);
      EXPECT_TRUE(p->background_disparity_q4().valid());
    } else {
      EXPECT_GT(sh_d, 0.5) << "without the test the shadow is matched (at the floor's disparity)";
      EXPECT_GT(sh_near, 0.9);
      EXPECT_EQ(p->diagnostics().bg_depth_dropped_px, 0u);
    }
  }
}

}  // namespace
}  // namespace hc::fw
