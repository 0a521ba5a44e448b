// firmware/background.hpp — per-pixel adaptive background model with an auto-adaptive threshold (Moro et al.).
#pragma once
#include <cstdint>
#include <memory>

#include "firmware/image.hpp"

namespace hc::fw {

struct BackgroundParams {
  int learn_frames = 60;         // frames of initial learning (and after relearn())
  int rate_shift_bg = 5;         // background pixels move 2^-rate_shift_bg of the way per frame
  int rate_shift_fg = 10;        // foreground pixels: much slower
  int min_threshold = 12;        // grey levels: the adaptive threshold never goes below this
  int k_sigma_q4 = 48;           // threshold = k * spread, k in 1/16 (48 = 3.0)
  int learn_step = 8;            // grey levels per frame the running median moves at the start of learning
  int global_change_pct = 70;    // this share of pixels foreground at once = a global change; its mask is
                                 // cleared. A gain step (the model scaled per channel explains the frame)
                                 // is followed at once by scaling the model and reclassifying the frame;
  int global_change_frames = 3;  // any other global change relearns after this many frames in a row (0 = never)
};

// Contract (implemented by the vision issue): init() once; apply() classifies each pixel of
// `frame` (same size/channels as init) into fg_mask (255 foreground, 0 background) and updates
// the model; background() is the current estimate in the frame's layout. No allocation after init.
// While learning (the first learn_frames frames, and after relearn() or a detected global change)
// the background is seeded from the first frame; then each pixel votes between the background and
// a challenger (the one seen most often wins; each moves by a running median's step, shrinking from
// learn_step to 1/8 level per frame), so people walking through do not stick; fg_mask is all 0. For
// learn_frames more frames, pixels whose vote was weak (a crowd hid them) go on voting, so the floor
// the crowd hid is taken once it has shown itself. Afterwards a pixel is foreground when a channel differs from
// the background by more than max(min_threshold, k * spread), spread being the pixel's running
// mean absolute deviation; background pixels update at 2^-rate_shift_bg, foreground ones at
// 2^-rate_shift_fg, and only background pixels update the spread (Moro's auto-adaptive threshold).
class BackgroundModel {
 public:
  BackgroundModel();
  ~BackgroundModel();
  BackgroundModel(BackgroundModel&&) noexcept;
  BackgroundModel& operator=(BackgroundModel&&) noexcept;
  [[nodiscard]] bool init(int width, int height, int channels, const BackgroundParams& p);
  void apply(ImageView<const std::uint8_t> frame, ImageView<std::uint8_t> fg_mask);
  ImageView<const std::uint8_t> background() const;
  void relearn();
  // Takes the frame's pixels inside the box [x0, x1] x [y0, y1] that fg_mask marks as the background
  // there at once (spread kept): a region judged to be background (ghost.hpp) is not left to the slow
  // foreground rate. When `only` is valid (same size), only pixels where it is non-zero are taken.
  // Returns the pixels taken.
  std::uint32_t absorb(ImageView<const std::uint8_t> frame, ImageView<const std::uint8_t> fg_mask, int x0, int y0,
                       int x1, int y1, ImageView<const std::uint8_t> only = {});
  bool learning() const;
  std::uint32_t global_changes() const;  // global changes (most pixels foreground for a few frames) since init
  std::uint32_t gain_rescales() const;   // of them, gain steps followed by scaling the model; the rest relearn
  std::uint32_t foreground_px() const;   // foreground pixels of the last apply()

 private:
  bool rescale_gain(ImageView<const std::uint8_t> frame);

  struct State;
  std::unique_ptr<State> s_;  // storage sized and allocated once in init()
};

}  // namespace hc::fw
