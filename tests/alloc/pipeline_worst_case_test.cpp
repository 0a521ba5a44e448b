// tests/alloc/pipeline_worst_case_test.cpp — the whole vision pipeline allocates nothing per frame, worst cases included:
// a full-frame chessboard foreground, and more people than the track table holds.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "firmware/pipeline.hpp"

namespace {

using hc::test::arm_allocation_counter;
using hc::test::disarm_allocation_counter;

constexpr int kW = hc::cap::kMaxWidth, kH = hc::cap::kMaxHeight;

hc::fw::PipelineConfig worst_config() {
  hc::fw::PipelineConfig c;
  c.width = kW;
  c.height = kH;
  c.channels = 3;
  c.focal_px = 513.5;
  c.cx_px = kW / 2.0;
  c.cy_px = kH / 2.0;
  c.baseline_mm = 120;
  c.fps = 30;
  c.max_disparity = hc::cap::kMaxDisparity;
  c.background.learn_frames = 5;
  c.background.global_change_frames = 0;  // the chessboard must stay foreground, not trigger relearning
  // Let small blocks pass as people, so that there are more candidates than track rows.
  c.label.min_region_px = 10;
  c.label.min_height_mm = 0;
  c.label.min_width_mm = 0;
  c.label.max_height_mm = 100000;
  c.label.max_width_mm = 100000;
  c.label.merge_mm = 0;
  c.track.birth_hits = 1;
  c.n_lines = 1;
  c.lines[0].p0 = {-3000, 2000, 5000};
  c.lines[0].p1 = {3000, 2000, 5000};
  c.lines[0].in_side = {0, 2000, 4000};
  c.n_zones = 1;
  c.zones[0].min = {-5000, -5000, 0};
  c.zones[0].max = {5000, 5000, 20000};
  return c;
}

std::uint8_t tex(int x, int y) { return static_cast<std::uint8_t>(((x * 73856093) ^ (y * 19349663)) >> 3); }

// kind 0: flat grey background; 1: full-frame 2-px chessboard, shifted by 6 px in the right image;
// 2: 80 textured 20x20 blocks (more than kMaxTracks), disparity 10 px, moving 1 px per frame.
void render(int kind, int frame, std::vector<std::uint8_t>& l, std::vector<std::uint8_t>& r) {
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      std::uint8_t lv = 100, rv = 100;
      if (kind == 1) {
        lv = (((x >> 1) + (y >> 1)) & 1) ? 230 : 20;
        rv = ((((x + 6) >> 1) + (y >> 1)) & 1) ? 230 : 20;
      } else if (kind == 2) {
        const int bx = (x + 1000 - frame) % 64, by = y % 48;
        if (bx >= 10 && bx < 30 && by >= 10 && by < 30) lv = static_cast<std::uint8_t>(160 + (tex(x + frame, y) & 63));
        const int xr = x + 10, bxr = (xr + 1000 - frame) % 64;
        if (bxr >= 10 && bxr < 30 && by >= 10 && by < 30) rv = static_cast<std::uint8_t>(160 + (tex(xr + frame, y) & 63));
      }
      for (int c = 0; c < 3; ++c) {
        l[(static_cast<std::size_t>(y) * kW + x) * 3 + c] = lv;
        r[(static_cast<std::size_t>(y) * kW + x) * 3 + c] = rv;
      }
    }
}

TEST(PipelineWorstCase, ChessboardAndOverfullTrackTableAllocateNothing) {
  auto pipe = std::make_unique<hc::fw::Pipeline>();
  ASSERT_EQ(pipe->init(worst_config()), hc::fw::PipelineStatus::ok);
  auto out = std::make_unique<hc::fw::PipelineOutput>();
  std::vector<std::uint8_t> l(static_cast<std::size_t>(kW) * kH * 3), r(l.size());
  hc::fw::FrameIn in;
  in.left = {l.data(), kW, kH, kW * 3, 3};
  in.right = {r.data(), kW, kH, kW * 3, 3};
  render(0, 0, l, r);
  for (int i = 0; i < 8; ++i) pipe->step(in, *out);  // learn the flat background (before arming)
  ASSERT_FALSE(out->background_learning);

  // Chessboard: foreground everywhere.
  render(1, 0, l, r);
  std::uint32_t max_fg = 0;
  arm_allocation_counter();
  for (int i = 0; i < 20; ++i) {
    pipe->step(in, *out);
    max_fg = std::max(max_fg, out->foreground_px);
  }
  EXPECT_EQ(disarm_allocation_counter(), 0u) << "chessboard frames allocated";
  EXPECT_GT(max_fg, static_cast<std::uint32_t>(kW * kH / 2)) << "the chessboard was not foreground";

  // More blocks than track rows.
  int max_tracks = 0;
  std::uint32_t table_full_before = pipe->diagnostics().track_table_full;
  int max_meas = 0;
  for (int f = 0; f < 40; ++f) {
    render(2, f, l, r);  // rendering allocates nothing either, but keep it outside the armed window
    arm_allocation_counter();
    pipe->step(in, *out);
    const std::size_t n = disarm_allocation_counter();
    ASSERT_EQ(n, 0u) << "frame " << f;
    max_tracks = std::max(max_tracks, out->n_tracks);
    max_meas = std::max(max_meas, pipe->diagnostics().measurements);
  }
  EXPECT_GT(max_meas, hc::cap::kMaxTracks) << "the scene did not offer more candidates than track rows";
  EXPECT_EQ(max_tracks, hc::cap::kMaxTracks);
  EXPECT_GT(pipe->diagnostics().track_table_full, table_full_before);
}

// A place left by something learned into the background, taken back with the vacated-place test
// switched on (ghost.hpp): absorbing it and matching the background again on the next frame
// allocate nothing either. A textured wall at disparity 8; learned with an object at 16 over
// x 200..329, y 150..329; then the wall shows through, with a floor strip at 17 along its foot.
TEST(PipelineWorstCase, AVacatedPlaceTakenBackAllocatesNothing) {
  hc::fw::PipelineConfig c = worst_config();
  c.ghost.vacated_max_kept_pct = hc::fw::kVacatedMaxKeptPctOn;
  auto pipe = std::make_unique<hc::fw::Pipeline>();
  ASSERT_EQ(pipe->init(c), hc::fw::PipelineStatus::ok);
  auto out = std::make_unique<hc::fw::PipelineOutput>();
  std::vector<std::uint8_t> l(static_cast<std::size_t>(kW) * kH * 3), r(l.size());
  hc::fw::FrameIn in;
  in.left = {l.data(), kW, kH, kW * 3, 3};
  in.right = {r.data(), kW, kH, kW * 3, 3};
  const auto scene = [&](bool learned) {
    const auto t = [](int x, int y, int k) {
      const std::uint32_t h = (static_cast<std::uint32_t>(x) * 73856093u) ^ (static_cast<std::uint32_t>(y) * 19349663u) ^
                              (static_cast<std::uint32_t>(k) * 83492791u);
      return static_cast<std::uint8_t>(40 + (h >> 7) % 180);
    };
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const bool rows = y >= 150 && y < 330, strip = y >= 310 && y < 330;
        std::uint8_t lv = t(x, y, 0), rv = t(x + 8, y, 0);
        if (rows && learned) {
          if (x >= 200 && x < 330) lv = t(x, y, 1);
          if (x + 16 >= 200 && x + 16 < 330) rv = t(x + 16, y, 1);
        } else if (strip) {
          if (x >= 200 && x < 330) lv = t(x, y, 2);
          if (x + 17 >= 200 && x + 17 < 330) rv = t(x + 17, y, 2);
        }
        for (int ch = 0; ch < 3; ++ch) {
          l[(static_cast<std::size_t>(y) * kW + x) * 3 + ch] = lv;
          r[(static_cast<std::size_t>(y) * kW + x) * 3 + ch] = rv;
        }
      }
  };
  scene(true);
  for (int i = 0; i < 8; ++i) pipe->step(in, *out);
  ASSERT_FALSE(out->background_learning);
  scene(false);
  arm_allocation_counter();
  for (int i = 0; i < 30; ++i) pipe->step(in, *out);
  EXPECT_EQ(disarm_allocation_counter(), 0u);
  EXPECT_GE(pipe->diagnostics().vacated_places, 1u) << "the place was not taken back: the test proved nothing";
}

}  // namespace
