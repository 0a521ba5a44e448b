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
};
inline constexpr int kGhostMovePx = 2;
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

// A ghost stays where it is; a bright fragment of a walking person that passes the test once moves on.
// So a region is taken for a ghost only after passing the test on GhostParams::frames frames at the same
// place (at most kGhostMaxMisses frames in a row without).
// Fixed table of kCapacity places; when full a new place is not remembered (judged again next frame).
class GhostPlaces {
 public:
  static constexpr int kCapacity = 16;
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
};

}  // namespace hc::fw
