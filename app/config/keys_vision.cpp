// app/config/keys_vision.cpp — configuration keys for background, shadow, stereo.
#include <cmath>
#include "config/keys.hpp"
#include "pipeline_config.hpp"

namespace hc::app {

static const KeyDesc kVisionKeys[] = {
    {"vision.background.learn_frames", KeyType::integer, "60", 1, 100000, nullptr,
     "frames the background is learnt for (each pixel votes for what it shows most often) at start, after relearn and after a global change; for as many frames more, pixels a crowd hid while learning go on voting, frames"},
    {"vision.background.rate_shift_bg", KeyType::integer, "5", 0, 15, nullptr,
     "background pixels move 2^-n of the way to the frame per frame (5 = 1/32)"},
    {"vision.background.rate_shift_fg", KeyType::integer, "10", 0, 15, nullptr,
     "foreground pixels move 2^-n per frame (much slower; >= rate_shift_bg)"},
    {"vision.background.min_threshold", KeyType::integer, "12", 0, 255, nullptr,
     "the per-pixel adaptive threshold never goes below this, grey levels"},
    {"vision.background.k_sigma", KeyType::real, "3.0", 0, 64, nullptr,
     "adaptive threshold = k x the pixel's mean absolute deviation (dimensionless)"},
    {"vision.background.learn_step", KeyType::integer, "8", 1, 255, nullptr,
     "running-median step at the start of learning, grey levels per frame (shrinks to 1/8)"},
    {"vision.background.global_change_pct", KeyType::integer, "70", 1, 100, nullptr,
     "share of the image foreground at once that counts as a global change (gain step), percent"},
    {"vision.background.global_change_frames", KeyType::integer, "3", 0, 1000, nullptr,
     "frames in a row of global change before the background is relearnt; 0 = never, frames"},
    {"vision.shadow.enabled", KeyType::boolean, "true", 0, 0, nullptr,
     "remove cast shadows from the foreground before stereo (Eq. (1))"},
    {"vision.shadow.alpha", KeyType::real, "0.4", 0, 1, nullptr,
     "alpha of Eq. (1): weight of Psi, ratio constancy among neighbours (alpha + beta <= 1)"},
    {"vision.shadow.beta", KeyType::real, "0.4", 0, 1, nullptr,
     "beta of Eq. (1): weight of Lambda, chromaticity constancy within the pixel"},
    {"vision.shadow.gamma", KeyType::real, "3.0", 1.01, 256, nullptr,
     "a shadow is at most gamma times darker than the background (the cone's lower bound, ratio)"},
    {"vision.shadow.max_ratio", KeyType::real, "0.977", 0.01, 4, nullptr,
     "a shadow is darker than the background: luminance ratio below this (the cone's upper bound)"},
    {"vision.shadow.threshold", KeyType::real, "0.5", 0, 255, nullptr,
     "theta below this is shadow (Psi and Lambda are scaled so ~1 = clearly an object)"},
    {"vision.stereo.block_radius", KeyType::integer, "5", 0, 7, nullptr,
     "matching window (2r+1) x (2r+1) pixels of sparse-census cost, r in pixels"},
    {"vision.stereo.uniqueness_pct", KeyType::integer, "3", 0, 100, nullptr,
     "best window cost must beat the best non-adjacent disparity by this margin, percent"},
    {"vision.stereo.lr_tolerance_px", KeyType::integer, "2", 0, 256, nullptr,
     "left-right check: right-to-left disparity may differ by this much, pixels"},
    {"vision.stereo.subpixel_sad", KeyType::boolean, "true", 0, 0, nullptr,
     "sub-pixel disparity from an equiangular fit of 5x5 SAD costs around the census winner (census costs alone lock to whole pixels)"},
    {"vision.fullframe.fill", KeyType::boolean, "true", 0, 0, nullptr,
     "full-frame matching only (headcount disparity without masks; never the per-frame subtraction stereo): drop winners the left border cut short, median of valid disparities, remove speckles, then fill short gaps with the farther neighbour (occlusions are background)"},
    {"vision.fullframe.median_radius", KeyType::integer, "2", 0, 3, nullptr,
     "full-frame: each valid disparity becomes the median of the valid ones in a (2r+1) x (2r+1) window (outliers, sub-pixel noise), r in pixels (0 = off)"},
    {"vision.fullframe.speckle_px", KeyType::integer, "100", 0, 1000000, nullptr,
     "full-frame: connected disparity blobs smaller than this are removed before filling, pixels (0 = off)"},
    {"vision.fullframe.speckle_diff_px", KeyType::real, "1.0", 0, 256, nullptr,
     "full-frame: neighbours belong to one blob when their disparities differ by at most this, px"},
    {"vision.fullframe.max_gap_px", KeyType::integer, "16", 0, 100000, nullptr,
     "full-frame: longest run of missing disparities along a row or column filled with the smaller of its two neighbours, pixels (0 = off; 100000 = fill every run, as in Hirschmuller's SGM evaluation)"},
    {"vision.fullframe.borders", KeyType::boolean, "true", 0, 0, nullptr,
     "full-frame: missing runs that touch the image border take their one valid neighbour (the border the window cannot reach)"},
    {"vision.bg_depth.enabled", KeyType::boolean, "true", 0, 0, nullptr,
     "drop foreground disparities not in front of the background surface (shadows, reflections); the background is matched once when learning ends"},
    {"vision.bg_depth.margin_px", KeyType::real, "0", 0, 16, nullptr,
     "a foreground pixel must be at least this much nearer (larger disparity) than the background there, px"},
    {"vision.bg_depth.max_range_mm", KeyType::integer, "0", 0, 1000000, nullptr,
     "the depth test applies only where the background is nearer than this; farther, people stand too little in front of it to tell, mm (0 = everywhere)"},
    {"vision.bg_depth.margin_pct", KeyType::integer, "2", 0, 100, nullptr,
     "... and at least this share of the background's disparity (the matcher's error on the background grows with it), %"},
    {"vision.ghost.enabled", KeyType::boolean, "true", 0, 0, nullptr,
     "a region that is the background surface lit again (the floor under the shadow of someone who stood still while the background learned, once they leave) is no person: it is dropped and taken into the background at once (needs vision.bg_depth.enabled)"},
    {"vision.ghost.surface_pct", KeyType::integer, "15", 0, 100, nullptr,
     "such a region's mean disparity is at most this much above the background's there, %"},
    {"vision.ghost.min_gain", KeyType::real, "1.0625", 1.0, 4.0, nullptr,
     "... and it is at least this many times brighter than the background (at most 1 / vision.shadow.gamma darker turned round: 3x)"},
    {"vision.ghost.frames", KeyType::integer, "8", 1, 1000, nullptr,
     "... frames in a row at the same place (a ghost stays put; a bright part of a walking person moves on), frames"},
    {"vision.ghost.max_chroma", KeyType::real, "0.9", 0, 8, nullptr,
     "... with the background's chromaticity: 8 x sum over channels of |I_c / sum I - B_c / sum B| at most this"},
    {"vision.ghost.vacated_max_kept_pct", KeyType::integer, "0", 0, 100, nullptr,
     "a region at a place someone left who was learned into the background (they stood or lingered there while it learned) is no person either: at most this share of the disparities in a person's size around it survived the depth test, % (0 = not tested, the default; 20 is the measured setting, docs/vision.md; also vision.ghost.frames where first seen; the background's disparity is then matched again)"},
    {"vision.ghost.vacated_min_behind_pct", KeyType::integer, "10", 0, 100, nullptr,
     "... and at least this share lay behind the learned background there (the surface the person hid), %"},
    {"vision.ghost.behind_px", KeyType::real, "0.375", 0, 16, nullptr,
     "... behind: farther than the learned background's disparity by more than this, px"},
    {"vision.ghost.vacated_min_disparity_px", KeyType::real, "4", 0, 256, nullptr,
     "... only for regions with at least this disparity: farther away a person stands too little in front of the surface behind, and someone standing or walking slowly there looks like a vacated place, px"},
};

std::span<const KeyDesc> vision_keys() { return kVisionKeys; }

namespace {
int to_q(double v, double scale) { return static_cast<int>(v * scale + (v >= 0 ? 0.5 : -0.5)); }
}  // namespace

bool apply_vision_keys(const Config& cfg, fw::PipelineConfig& out, std::string& err) {
  fw::BackgroundParams& b = out.background;
  b.learn_frames = static_cast<int>(cfg.get_int("vision.background.learn_frames"));
  b.rate_shift_bg = static_cast<int>(cfg.get_int("vision.background.rate_shift_bg"));
  b.rate_shift_fg = static_cast<int>(cfg.get_int("vision.background.rate_shift_fg"));
  b.min_threshold = static_cast<int>(cfg.get_int("vision.background.min_threshold"));
  b.k_sigma_q4 = to_q(cfg.get_real("vision.background.k_sigma"), 16);
  b.learn_step = static_cast<int>(cfg.get_int("vision.background.learn_step"));
  b.global_change_pct = static_cast<int>(cfg.get_int("vision.background.global_change_pct"));
  b.global_change_frames = static_cast<int>(cfg.get_int("vision.background.global_change_frames"));
  if (b.rate_shift_fg < b.rate_shift_bg) {
    err = "vision.background.rate_shift_fg must be >= vision.background.rate_shift_bg";
    return false;
  }
  fw::ShadowParams& s = out.shadow;
  s.enabled = cfg.get_bool("vision.shadow.enabled");
  s.alpha_q8 = to_q(cfg.get_real("vision.shadow.alpha"), 256);
  s.beta_q8 = to_q(cfg.get_real("vision.shadow.beta"), 256);
  s.gamma_q8 = to_q(cfg.get_real("vision.shadow.gamma"), 256);
  s.max_ratio_q8 = to_q(cfg.get_real("vision.shadow.max_ratio"), 256);
  s.threshold_q8 = to_q(cfg.get_real("vision.shadow.threshold"), 256);
  if (s.alpha_q8 + s.beta_q8 > 256 || s.alpha_q8 + s.beta_q8 <= 0) {
    err = "vision.shadow.alpha + vision.shadow.beta must be in (0, 1]";
    return false;
  }
  fw::StereoParams& st = out.stereo;
  st.max_disparity = out.max_disparity;
  st.block_radius = static_cast<int>(cfg.get_int("vision.stereo.block_radius"));
  st.uniqueness_pct = static_cast<int>(cfg.get_int("vision.stereo.uniqueness_pct"));
  st.lr_tolerance_px = static_cast<int>(cfg.get_int("vision.stereo.lr_tolerance_px"));
  out.subpixel.enabled = cfg.get_bool("vision.stereo.subpixel_sad");
  out.bg_depth.enabled = cfg.get_bool("vision.bg_depth.enabled");
  out.bg_depth.margin_q4 = static_cast<int>(std::lround(cfg.get_real("vision.bg_depth.margin_px") * 16));
  out.bg_depth.margin_pct = static_cast<int>(cfg.get_int("vision.bg_depth.margin_pct"));
  out.bg_depth_max_range_mm = static_cast<double>(cfg.get_int("vision.bg_depth.max_range_mm"));
  out.ghost.enabled = cfg.get_bool("vision.ghost.enabled");
  out.ghost.surface_pct = static_cast<int>(cfg.get_int("vision.ghost.surface_pct"));
  out.ghost.frames = static_cast<int>(cfg.get_int("vision.ghost.frames"));
  out.ghost.min_gain_q8 = static_cast<int>(std::lround(cfg.get_real("vision.ghost.min_gain") * 256));
  out.ghost.max_chroma_q8 = static_cast<int>(std::lround(cfg.get_real("vision.ghost.max_chroma") * 256));
  out.ghost.vacated_max_kept_pct = static_cast<int>(cfg.get_int("vision.ghost.vacated_max_kept_pct"));
  out.ghost.vacated_min_behind_pct = static_cast<int>(cfg.get_int("vision.ghost.vacated_min_behind_pct"));
  out.ghost.behind_q4 = static_cast<int>(std::lround(cfg.get_real("vision.ghost.behind_px") * 16));
  out.ghost.vacated_min_disparity_q4 = static_cast<int>(std::lround(cfg.get_real("vision.ghost.vacated_min_disparity_px") * 16));
  return true;
}

bool fullframe_fill_keys(const Config& cfg, fw::DisparityFillParams& out) {
  out.median_radius = static_cast<int>(cfg.get_int("vision.fullframe.median_radius"));
  out.speckle_max_px = static_cast<int>(cfg.get_int("vision.fullframe.speckle_px"));
  out.speckle_diff_q4 = static_cast<int>(std::lround(cfg.get_real("vision.fullframe.speckle_diff_px") * 16));
  out.max_gap_px = static_cast<int>(cfg.get_int("vision.fullframe.max_gap_px"));
  out.borders = cfg.get_bool("vision.fullframe.borders");
  return cfg.get_bool("vision.fullframe.fill");
}

}  // namespace hc::app
