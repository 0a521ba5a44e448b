// firmware/labeling.hpp — person candidates: connected components of the disparity image, 3D size filters.
#pragma once
#include <cstdint>
#include <memory>

#include "firmware/capacity.hpp"
#include "firmware/image.hpp"

namespace hc::fw {

struct LabelParams {
  int disparity_step_q4 = 16;      // neighbours join when their disparities differ by at most this
  int min_fragment_px = 8;         // the labeler drops regions smaller than this (noise specks)
  int min_region_px = 40;          // a person candidate (after merging fragments) has at least this many
  int merge_mm = 500;              // fragments whose centres are this close horizontally (across the
                                   // world's up direction) and whose image columns overlap are one
                                   // person (holes in the disparity split people)
  int merge_vertical_mm = 2000;    // ... and at most this far apart along up (head and feet of one person)
  // The world's up direction in the camera frame, x 4096 (unit vector). Under a tilted camera the
  // head and the legs of one person differ in z by height x sin(tilt), so fragments are compared
  // across this direction, not in camera z. Default: camera y points down (no tilt). The pipeline
  // sets it from the floor plane of the first count line.
  std::int32_t up_q12[3] = {0, -4096, 0};
  // 3D size of a person (paper Sec. 3), from the region's box at its depth. The box height is the
  // person's extent in the image plane, foreshortened by the camera's tilt: a 1.0 m child seen from
  // 7.5 m up at 40 deg measures 820-880 mm, and a small far person's visible width 230-240 mm, so
  // the lower bounds are 600 / 150 mm (who is counted is each line's min_height_mm, on the head).
  int min_height_mm = 600, max_height_mm = 2300;
  int min_width_mm = 150, max_width_mm = 1500;
  // A region whose box reaches the top or bottom rows the matcher sees (border_rows from the edge)
  // may be a person the border cuts: its box height is only what is in view (head and shoulders of
  // someone near the camera), so it is held to this lower bound instead of min_height_mm.
  int cut_min_height_mm = 450;
  int image_height = 0;            // rows of the image, for the test above (0 = unknown: never cut)
  int border_rows = 0;             // rows at the top and bottom the matcher cannot reach (its window radius)
};

// One connected region of the disparity image (image coordinates, 1/16 px where marked).
struct Region {
  std::int32_t n_px = 0;
  std::int32_t cog_u_q4 = 0, cog_v_q4 = 0;   // centre of gravity
  std::int32_t disparity_q8 = 0;             // mean disparity of the region, 1/256 px (refine_disparity_q8 sharpens it)
  std::int16_t min_u = 0, min_v = 0, max_u = 0, max_v = 0;  // bounding box, inclusive
};

// A region measured in 3D (Eqs. (2)-(3)), in the camera frame, mm.
struct Measurement {
  std::int32_t u_q4 = 0, v_q4 = 0;            // the EKF's measurement (u, v, d): centre, 1/16 px
  std::int32_t d_q8 = 0;                      // and disparity, 1/256 px
  std::int32_t x_mm = 0, y_mm = 0, z_mm = 0;
  std::int32_t width_mm = 0, height_mm = 0;   // from the bounding box and z
  std::int32_t top_y_mm = 0;                  // y of the box's top row at the region's depth (head)
  std::int32_t n_px = 0;
  std::int16_t min_u = 0, min_v = 0, max_u = 0, max_v = 0;  // the region's box (image)
  std::uint8_t rgb[3] = {0, 0, 0};            // mean colour of its pixels (region_colour); grey: all equal
  bool has_colour = false;
};

// Camera geometry in fixed point, made once at configuration time.
struct StereoGeometry {
  std::int64_t baseline_q8 = 0;   // b, mm * 256
  std::int64_t focal_q8 = 0;      // f/p, px * 256
  std::int32_t cx_q4 = 0, cy_q4 = 0;  // u0, v0 in 1/16 px
  [[nodiscard]] static StereoGeometry make(double baseline_mm, double focal_px, double cx_px, double cy_px);
};

// Eqs. (2)-(3) in integer mm: z = b f / (d p) = b * 16 * (f/p) / d_q4; x = z (p/f)(u - u0) = b (u - u0) / d;
// y likewise. false (no output) for d_q4 <= 0.
bool measure_point(const StereoGeometry& g, std::int32_t u_q4, std::int32_t v_q4, std::int32_t d_q4,
                   std::int32_t& x_mm, std::int32_t& y_mm, std::int32_t& z_mm);
// The same with the disparity in 1/256 px (a region's mean is finer than one pixel's 1/16 px: at
// 3 px disparity one 1/16 step is 2 % of z).
bool measure_point_q8(const StereoGeometry& g, std::int32_t u_q4, std::int32_t v_q4, std::int32_t d_q8,
                      std::int32_t& x_mm, std::int32_t& y_mm, std::int32_t& z_mm);
// A length of `px` image pixels at disparity d_q4, in mm (= z * px * p / f = b * px / d).
std::int32_t pixels_to_mm(const StereoGeometry& g, std::int32_t px, std::int32_t d_q4);
std::int32_t pixels_to_mm_q8(const StereoGeometry& g, std::int32_t px, std::int32_t d_q8);

// The region counter's worst case. With 8-connectivity a pixel takes a new provisional label only
// when none of its four already-visited neighbours (W, NW, N, NE) joins it. For a plain mask (all
// disparities equal) the densest pattern of pixels that never touch is one pixel in every 2x2 cell
// (a "dots" pattern; a chessboard is ONE region under 8-connectivity), so ceil(W/2)*ceil(H/2)
// provisional labels. Adversarial disparities (a chessboard whose squares differ by more than
// disparity_step) can make every foreground pixel its own label; we do not size for that.
// When the table is full, a pixel that needs a new label is left unlabeled: it belongs to no region
// and is counted in overflow_px(). Regions after merging beyond kMaxRegions are dropped
// (counted in dropped_regions()); the table is reused every frame.
inline constexpr int kMaxProvisionalLabels = ((hc::cap::kMaxWidth + 1) / 2) * ((hc::cap::kMaxHeight + 1) / 2);

// Thread safety: one thread. init() allocates once; label() never allocates.
class Labeler {
 public:
  Labeler();
  ~Labeler();
  Labeler(const Labeler&) = delete;
  Labeler& operator=(const Labeler&) = delete;
  [[nodiscard]] bool init(int width, int height, const LabelParams& p);
  // Regions of at least p.min_fragment_px pixels; when more than out_capacity qualify the largest are
  // kept (the others counted in dropped_regions()).
  // Returns the number written to `out`.
  int label(ImageView<const std::uint16_t> disparity_q4, Region* out, int out_capacity);
  std::uint32_t overflow_px() const { return overflow_px_; }
  std::uint32_t dropped_regions() const { return dropped_regions_; }
  int provisional_labels() const { return n_labels_; }

 private:
  std::int32_t find(std::int32_t a);
  std::int32_t join(std::int32_t a, std::int32_t b);
  // Two ways to the same regions: whole runs of joined pixels at a time (false when the per-pixel
  // scan would have filled the label table: then nothing is written), and the per-pixel scan.
  bool label_runs(ImageView<const std::uint16_t> disparity_q4);
  void label_pixels(ImageView<const std::uint16_t> disparity_q4);
  int select_regions(Region* out, int out_capacity);

  struct Storage;
  std::unique_ptr<Storage> s_;
  LabelParams p_;
  int width_ = 0, height_ = 0;
  int n_labels_ = 0;  // provisional labels of the per-pixel scan (also when runs were labelled)
  int n_table_ = 0;   // entries of the label table in use
  std::uint32_t overflow_px_ = 0, dropped_regions_ = 0;
};

// One region as a candidate: Eqs. (2)-(3) at its centre of gravity and disparity, its box's 3D
// size at that depth. false when it cannot be measured or its size is not a person's (p's bounds).
bool measure_region(const StereoGeometry& g, const LabelParams& p, const Region& r, Measurement& m);

// Turns regions into 3D measurements: merges fragments of one person (p.merge_mm; `regions` is
// rewritten in place), then drops candidates smaller than p.min_region_px or whose 3D size is not a
// person's. Returns the number written (at most out_capacity; the rest are counted in *dropped).
int measure_regions(const StereoGeometry& g, const LabelParams& p, Region* regions, int n_regions,
                    Measurement* out, int out_capacity, std::uint32_t* dropped, int* n_merged = nullptr);

}  // namespace hc::fw
