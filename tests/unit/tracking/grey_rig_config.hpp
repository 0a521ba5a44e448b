// tests/unit/tracking/grey_rig_config.hpp — the pipeline configuration of the small grey synthetic rigs (focal 200 px, baseline 120 mm).
#pragma once

#include "firmware/pipeline.hpp"

namespace hc::fw::test {

// A w x h grey camera pair at 30 frames/s, disparities up to 32 px, shadow detection off (what
// the rigs test is left to the depth test and what follows it).
inline PipelineConfig grey_rig_config(int w, int h) {
  PipelineConfig c;
  c.width = w;
  c.height = h;
  c.channels = 1;
  c.focal_px = 200;
  c.cx_px = w / 2.0;
  c.cy_px = h / 2.0;
  c.baseline_mm = 120;
  c.fps = 30;
  c.max_disparity = 32;
  c.shadow.enabled = false;
  return c;
}

}  // namespace hc::fw::test
