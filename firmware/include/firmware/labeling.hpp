// firmware/labeling.hpp — person candidates: connected components of the disparity image, 3D size filters.
#pragma once
#include <cstdint>

namespace hc::fw {

struct LabelParams {
  int disparity_step_q4 = 16;      // neighbours join when their disparities differ by at most this
  int min_region_px = 40;          // smaller regions are noise
  int min_height_mm = 900, max_height_mm = 2300;  // 3D size of a person (paper Sec. 3)
  int min_width_mm = 250, max_width_mm = 1500;
};

}  // namespace hc::fw
