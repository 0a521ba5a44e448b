// app/commands/eval_view.hpp — whether a truth person is wholly in the stereo view, for `headcount eval`'s 3D error.
#pragma once

namespace hc::app {

// A person's visible box (left image, pixels) is wholly in view when it is clear of the image
// border and of the left image's strip that the right camera cannot see at the person's disparity:
// the match of left column u lies at u - d, and the matcher's window needs block_radius more
// columns, so columns u < d + block_radius have no full match. d = baseline_mm * focal_px / z_mm.
// A person partly outside that view is measured from the part the matcher sees (its centre is off
// by construction), so `headcount eval` reports their 3D error apart.
inline bool wholly_in_stereo_view(int bbox_x, int bbox_y, int bbox_w, int bbox_h, double z_mm, int width, int height,
                                  double baseline_mm, double focal_px, int block_radius) {
  if (bbox_w <= 0 || bbox_h <= 0 || z_mm <= 0) return false;
  const double d_px = baseline_mm * focal_px / z_mm;
  return bbox_x >= d_px + block_radius && bbox_y > 0 && bbox_x + bbox_w < width && bbox_y + bbox_h < height;
}

}  // namespace hc::app
