// firmware/split.hpp — splits a region that holds several people: side by side, one behind another (rows or columns).
#pragma once
#include <cstdint>

#include "firmware/image.hpp"
#include "firmware/labeling.hpp"

namespace hc::fw {

// Why: people walking side by side at about the same depth are one connected region; dropping it
// for being too wide for a person loses all of them (the dense scenarios' main miss). A region
// whose 3D width exceeds split_width_mm is cut into k = round(width / person_width_mm) pieces
// (2..kMaxPieces) at the lowest points of its column profile (disparity pixels per image column,
// lightly smoothed) near the even cuts; each piece gets its own statistics from the disparity image.
//
// Why the second cut: a person standing behind another, seen over their shoulder, joins them when
// their disparities differ by less than the labeler's step (at 10 m and 320x240, 1.5 m of depth is
// 0.5 px). Under a camera tilted down, one person's disparity *grows* toward the top of the image
// (the head is nearer than the feet along the optical axis); a person behind is farther and higher
// in the image. So a region whose upper rows are farther than its lower rows by more than
// split_depth_mm is two people, cut at the row where the two depths separate best. "Farther" is
// measured along the floor (the horizontal distance from the camera, floor_fwd): under a tilt the
// visible upper body of the one behind is nearer in camera z than their centre, which hid up to
// half of a 700 mm gap from a comparison in z; along the floor one upright person's rows all lie
// within a body depth of each other.
//
// Why the third cut: two people side by side but at different depths, the nearer one partly in
// front of the farther one, are one region when the matcher's window smears a ramp of disparities
// across the occlusion edge (each step under the labeler's, the ramp spanning 0.7 px and more); the
// region is no wider than one person plus a bit, so the width cut does not fire, and the depth is
// not layered by rows. A region whose left and right columns differ in depth by more than
// side_depth_mm (either side nearer), and by at least side_min_step_q4 of disparity, is two people, cut
// at the column where the two depths separate best. One person's columns differ little: a body is about
// 300 mm deep; far away the step floor keeps the matcher's error on a few columns from cutting one.
struct SplitParams {
  int split_width_mm = 850;   // wider than this: more than one person (0 = never split)
  int person_width_mm = 550;  // the width one piece stands for
  int tolerance_q4 = 16;      // pixels of the box whose disparity is this close to the region's belong to it
  int split_depth_mm = 600;   // upper rows farther than the lower rows by more than this: two people (0 = never)
  int side_depth_mm = 600;    // left and right columns differ in depth by more than this: two people (0 = never)
  int side_min_step_q4 = 6;   // ... and in disparity by at least this, 1/16 px
  int min_piece_px = 40;      // each part of a depth cut has at least this many pixels
  // The horizontal forward direction in the camera frame, (0, fy, fz) / norm: the optical axis
  // with the world's up taken out (set_floor_forward; a level camera: the axis itself). The depth
  // cut compares distances along it.
  struct FloorForward {
    std::int64_t fy = 0, fz = 1, norm = 1;
  } floor_fwd;
};
inline constexpr int kMaxPieces = 6;
inline constexpr int kDepthCutMinHeightMm = 1200;  // shorter regions (box height at their depth) are not tried

// Configuration time: floor_fwd from the world's up direction in the camera frame (unit x 4096,
// LabelParams::up_q12): z - (z . up) up, without its x term (camera roll is small). A camera looking
// straight down keeps the axis.
void set_floor_forward(const std::int32_t up_q12[3], SplitParams& p);

// Statistics of the pixels within columns [u0, u1] and rows [v0, v1] whose disparity lies in
// [lo_q4, hi_q4] (the membership rule of every cut; 0 = no disparity is never a member).
Region piece_stats(ImageView<const std::uint16_t> disp, int u0, int u1, int v0, int v1, std::int32_t lo_q4,
                   std::int32_t hi_q4);
// Per column of the box [u0, u1] x [v0, v1]: how many of its pixels have a disparity within
// tolerance_q4 of mean_q4 (profile[0] is column u0). The width cut and the guided cut choose their
// columns on it.
void column_profile(ImageView<const std::uint16_t> disp, int u0, int u1, int v0, int v1, std::int32_t mean_q4,
                    int tolerance_q4, std::int32_t* profile);
// The column x in [lo, hi] where the profile, smoothed 1-2-1, is lowest (the first such); fallback
// when the range is empty. Needs hi + 1 < the profile's length.
int lowest_column(const std::int32_t* profile, int lo, int hi, int fallback);

// The width cut (above): rewrites regions[0..n) in place and appends the extra pieces while
// capacity allows (a region that cannot be split within capacity is left whole). Returns the new
// count. No allocation.
int split_wide_regions(const StereoGeometry& g, ImageView<const std::uint16_t> disparity_q4, const SplitParams& p,
                       Region* regions, int n, int capacity);
// The depth cut (above): each region at most once; the upper part is appended while capacity
// allows (else the region is left whole). Returns the new count. No allocation.
int split_depth_layers(const StereoGeometry& g, ImageView<const std::uint16_t> disparity_q4, const SplitParams& p,
                       Region* regions, int n, int capacity);
// The side cut (above): each region at most once; the right part is appended while capacity allows
// (else the region is left whole). Returns the new count. No allocation.
int split_depth_sides(const StereoGeometry& g, ImageView<const std::uint16_t> disparity_q4, const SplitParams& p,
                      Region* regions, int n, int capacity);

}  // namespace hc::fw
