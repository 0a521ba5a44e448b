// firmware/ghost.hpp — a foreground region that is the background surface itself, lit again (a learned shadow gone).
#pragma once
#include <cstdint>

#include "firmware/image.hpp"
#include "firmware/labeling.hpp"

namespace hc::fw {

// Why: someone standing still while the background learns is learned with the shadow they cast.
// When they walk off, their own silhouette is no ghost (the floor it reveals lies behind the learned
// background, and the depth test drops it), but the floor under their shadow lights up again: a
// patch brighter than the background, with its colour, at the background's own depth. Per pixel
// the depth test cannot drop it (at 12 m and 320x240 the floor's disparity is 2.6 px and the matcher
// is a few 1/16 px off there), so it is labeled as a region and tracked as a person for as long as
// the background needs to absorb it (2^rate_shift_fg frames: a minute). Judged as a whole region it
// is plain: its pixels (the box's, with a disparity within tolerance of the region's) are
//  - on the background surface: mean disparity <= mean background disparity x (1 + surface_pct),
//  - lit, not changed: brighter than the background by at least min_gain_q8 and at most
//    max_gain_q8 (the shadow cone of shadow.hpp turned round), with the background's chromaticity
//    (8 x sum_c |I_c / sum I - B_c / sum B| below max_chroma_q8, 1/256).
// A person stands in front of the surface behind them (their mean disparity is 15-25 % above the
// floor's behind them under a tilted camera), and is rarely the floor's colour AND brighter.
// Why the margins are wide (15 %, 0.9): on a ghost the matcher itself is biased (a patch of soft
// texture whose right-image mask is a shifted ghost too: +11 % on a simulated gallery floor, truth
// and learned background agreeing within 1 %), and a shadow shifts chromaticity (skylight fills it),
// so the floor lit again is not quite the colour of its learned shadowed self (0.4-0.9 measured
// after Bayer demosaicing). What keeps walking people out is the 8 frames at one place.
struct GhostParams {
  bool enabled = true;
  int surface_pct = 15;       // mean disparity at most this much above the background's, %
  int min_gain_q8 = 272;      // at least 1/16 brighter than the background, 1/256
  int max_gain_q8 = 768;      // at most 3x brighter (a shadow darkens by at most gamma = 3), 1/256
  int max_chroma_q8 = 230;    // chromaticity distance to the background, 1/256 (grey images: not tested)
  int min_known_pct = 50;     // at least this share of the pixels has a background disparity
  int tolerance_q4 = 16;      // the region's pixels: disparity within this of the region's
  int frames = 8;             // judged so at the same place (centre within kGhostMovePx) on this many frames
  // The vacated place (is_vacated_place below); vacated_max_kept_pct 0 = not tested, the default
  // (kVacatedMaxKeptPctOn turns it on; why it is off: docs/accuracy.md, session 24).
  int vacated_max_kept_pct = 0;     // at most this share of the box's disparities survived the depth test, %
  int vacated_min_behind_pct = 10;  // ... and at least this share lay behind the learned background, %
  int behind_q4 = 6;                // "behind": farther than the background's disparity by more than this, 1/16 px
  int vacated_min_disparity_q4 = 64;  // only regions with at least this disparity (4 px; beyond, people look vacated), 1/16 px
  int vacated_width_mm = 800, vacated_height_mm = 1800;  // the place judged: at least a person's size (below)
};
inline constexpr int kGhostMovePx = 2;
inline constexpr int kVacatedMaxKeptPctOn = 20;  // the setting measured in session 24
inline constexpr int kGhostMaxMisses = 3;  // a place not passing the test this many frames in a row is forgotten

// True when region r of the left image is a revealed background surface (above). frame and
// background are the left camera's image and learned background (same layout), disparity_q4 the
// matcher's output, bg_disparity_q4 the background's. Reads the region's box only, on a grid of at
// most kGhostGrid x kGhostGrid points (sums over a region: a sample does; cost per region is then
// bounded, not its area); no allocation.
inline constexpr int kGhostGrid = 24;
bool is_revealed_surface(ImageView<const std::uint8_t> frame, ImageView<const std::uint8_t> background,
                         ImageView<const std::uint16_t> disparity_q4, ImageView<const std::uint16_t> bg_disparity_q4,
                         const Region& r, const GhostParams& p);

// Why a second kind: someone who stood (or lingered) in view while the background learned is
// learned into both backgrounds and the background's disparity. When they leave, the surface they
// hid shows through: foreground in the image, and its disparity is the floor's or the wall's, at
// or behind the learned "background" (their own depth). The depth test drops nearly all of it, but
// what it leaves (matcher noise 0.1-0.5 px above a surface it is biased on) labels as a region that
// stays put and is tracked as a person for the minute the slow foreground rate needs (a track for
// 128 frames at the place of a person who stood through learning, docs/accuracy.md session 24).
// Judged over the region's box, grown about its centre to at least min_w_px x min_h_px (a
// person's size at the region's depth: what is left of a vacated place can be a compact blob of a
// few dozen pixels, all of them kept, inside a silhouette of dropped ones), with the depth test's
// per-pixel record (bg_depth.hpp; only pixels that had a disparity count): a vacated place has few
// disparities that survived the test (0-29 % on the ghosts measured) and many behind the learned
// background (12-100 %); a person, even one standing still, keeps most (84-97 % on average at
// 4-16 m) and has few behind (under 6 % on average). Far away that fails: a person walking slowly
// away at 16-19 m looked vacated (22-29 % kept, 11-24 % behind), so regions under
// vacated_min_disparity_q4 are not judged, and the pipeline confirms vacated places in a table
// that does not follow the region (GhostPlaces(false)). Its pixels are then taken into both
// backgrounds (the region's box, and the window's dropped pixels and those without a disparity:
// the place itself, not a passer-by), and the background's disparity is matched again, so that
// people walking over the place later are judged against the surface that is really there.
// drop_mask is drop_background_depth()'s record of this frame (kDepth*). The box is sampled as in
// is_revealed_surface; fewer than kVacatedMinSamples judged pixels decide nothing. No allocation.
inline constexpr int kVacatedMinSamples = 16;
// The window judged: r's box grown about its centre to at least min_w_px x min_h_px, clipped to a
// width x height image (x0 > x1 when nothing is left).
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
};
PixelBox vacated_window(const Region& r, int min_w_px, int min_h_px, int width, int height);
bool is_vacated_place(ImageView<const std::uint16_t> disparity_q4, ImageView<const std::uint16_t> bg_disparity_q4,
                      ImageView<const std::uint8_t> drop_mask, const Region& r, int min_w_px, int min_h_px,
                      const GhostParams& p);

// A ghost stays where it is; a bright fragment of a walking person that passes the test once moves on.
// So a region is taken for a ghost only after passing the test on GhostParams::frames frames at the same
// place (at most kGhostMaxMisses frames in a row without).
// Fixed table of kCapacity places; when full a new place is not remembered (judged again next frame).
// With follow = false a place stays where it was first seen (a vacated place does not move at all;
// someone far away walking slowly moves less than kGhostMovePx a frame, but not over `frames`).
class GhostPlaces {
 public:
  static constexpr int kCapacity = 16;
  explicit GhostPlaces(bool follow = true) : follow_(follow) {}
  void begin_frame();
  // Region r passed is_revealed_surface() this frame: true once it has at one place for `frames` frames.
  bool confirm(const Region& r, int frames);
  void end_frame();  // places not seen for more than kGhostMaxMisses frames are forgotten
  void clear();      // forget every place (the background was relearned)

 private:
  struct Place {
    std::int32_t u_q4 = 0, v_q4 = 0;
    std::int32_t frames = 0;  // frames it passed the test here; 0 = empty
    std::int32_t misses = 0;  // frames in a row it did not
    bool seen = false;
  };
  Place places_[kCapacity];
  bool follow_ = true;
};

}  // namespace hc::fw
