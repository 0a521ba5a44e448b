// firmware/pipeline.hpp — one frame in, tracks, crossing events and zone occupancy out.
#pragma once
#include <cstdint>
#include <memory>
#include "firmware/capacity.hpp"
#include "firmware/background.hpp"
#include "firmware/bg_depth.hpp"
#include "firmware/counting.hpp"
#include "firmware/ghost.hpp"
#include "firmware/guided_split.hpp"
#include "firmware/image.hpp"
#include "firmware/labeling.hpp"
#include "firmware/refine.hpp"
#include "firmware/shadow.hpp"
#include "firmware/split.hpp"
#include "firmware/stereo.hpp"
#include "firmware/subpixel.hpp"
#include "firmware/tracker.hpp"

namespace hc::fw {

// Configuration-time parameters (floating point allowed here; init() converts to fixed point).
struct PipelineConfig {
  int width = 0, height = 0;
  int channels = 3;            // 3 = RGB8, 1 = gray8
  double focal_px = 0, cx_px = 0, cy_px = 0, baseline_mm = 0, fps = 30;
  int max_disparity = hc::cap::kMaxDisparity;
  int n_lines = 0;
  CountLineDef lines[hc::cap::kMaxLines];
  int n_zones = 0;
  ZoneDef zones[hc::cap::kMaxZones];
  // Stage parameters (each stage's header documents them; docs/config.md maps keys to them).
  BackgroundParams background;
  ShadowParams shadow;
  StereoParams stereo;
  SubpixelParams subpixel;
  BgDepthParams bg_depth;
  double bg_depth_max_range_mm = 0;
  GhostParams ghost;  // the depth test applies where the background is nearer (0 = everywhere)
  LabelParams label;
  RefineParams refine;
  SplitParams split;
  GuidedSplitParams guided;
  TrackParams track;
  int count_confirm_frames = 1;  // Counter::init's confirm_frames
  int count_margin_mm = 50;      // added to every line's hysteresis_mm for counting (not for the truth); < 0: bad_parameter
  int count_pickup_speed_mm_s = 300;  // Counter::init's pickup speed (0 = off), mm/s
  int report_misses = 5;              // TrackReport::reported: at most this many frames predicted only
};

struct FrameIn {
  ImageView<const std::uint8_t> left;   // rectified, `channels` interleaved bytes per pixel
  ImageView<const std::uint8_t> right;
  std::uint64_t timestamp_us = 0;
};

struct TrackReport {
  std::uint32_t id = 0;
  Vec3Mm pos;                     // centre of gravity, camera frame
  std::int32_t height_mm = 0;     // 3D height of the person's region
  std::int16_t u_px = 0, v_px = 0;  // projected centre of gravity
  std::int32_t disparity_q4 = 0;
  bool confirmed = false;
  std::int32_t misses = 0;        // frames predicted only since its last measurement (0: measured now)
  // Confirmed and measured within the last PipelineConfig::report_misses frames: the positions the
  // appliance publishes (the Modbus track rows, replay --tracks, eval's MOTA). A track predicted only
  // for longer is still tracked, counts crossings and stays in people_tracked and zone occupancy (a
  // person hidden for a moment is still there), but its position is not shown: it is a guess, after
  // a few frames more often off by over 0.5 m than not.
  bool reported = false;
};

enum class Direction : std::uint8_t { in = 0, out = 1 };

struct CrossingEvent {
  std::uint8_t line = 0;  // index into PipelineConfig::lines
  Direction direction = Direction::in;
  std::uint32_t track_id = 0;
};

inline constexpr int kMaxEventsPerFrame = 2 * hc::cap::kMaxTracks;  // each track crosses at most two lines a frame

struct StageTimes {
  std::uint32_t background_us = 0, shadow_us = 0, stereo_us = 0, label_us = 0, track_us = 0, count_us = 0;
};

struct PipelineOutput {
  std::uint32_t frame = 0;            // frames processed since init
  int n_tracks = 0;                   // rows used in `tracks` (confirmed and tentative)
  TrackReport tracks[hc::cap::kMaxTracks];
  int people_tracked = 0;             // confirmed tracks, reported or not (zones count them all too)
  int n_events = 0;                   // crossings in this frame; never more than kMaxEventsPerFrame
  CrossingEvent events[kMaxEventsPerFrame];
  int n_zones = 0;
  std::uint16_t zone_occupancy[hc::cap::kMaxZones] = {};
  bool background_learning = false;
  std::uint32_t foreground_px = 0;
  std::uint32_t dropped_measurements = 0;  // candidates beyond kMaxMeasurements this frame
  StageTimes times;                   // filled only when a clock is provided to step()
};

// Per-frame figures of the last step() and fault counters since init (for tools and the console).
struct PipelineDiagnostics {
  int regions = 0;                      // labeled regions of the last frame
  int measurements = 0;                 // of them, person-sized (offered to the tracker)
  std::uint32_t label_overflow_px = 0;  // last frame: pixels left unlabeled (label table full)
  std::uint32_t dropped_regions = 0;    // last frame: regions beyond kMaxRegions
  std::uint32_t bg_depth_dropped_px = 0;  // last frame: foreground disparities on or behind the background
  std::uint32_t track_table_full = 0;   // since init: new people not tracked (table full)
  std::uint32_t ambiguous_updates = 0;  // since init: predict-only updates (merged measurement)
  std::uint32_t bad_covariance = 0;     // since init: tracks dropped for a non-positive covariance
  std::uint32_t handovers = 0;          // since init: line sides handed to a new track (ID switch)
  std::uint32_t reidentified = 0;       // since init: new tracks that took the id of one given up nearby
  std::uint32_t pending_dropped = 0;    // since init: crossings made while predicted only, never confirmed
  std::uint32_t ghost_regions = 0;      // since init: ghost regions absorbed (ghost.hpp), both kinds
  std::uint32_t vacated_places = 0;     // since init: of them, places left by someone learned into the background
  std::uint32_t guided_cuts = 0;        // since init: candidates cut between the tracks inside them (guided_split.hpp)
};

enum class PipelineStatus : std::uint8_t { ok = 0, bad_geometry, too_large, bad_parameter };

class PipelineImpl;

// Thread safety: one thread. init() allocates the stage storage once (its size fixed at compile
// time by the board's capacities); step() never allocates.
class Pipeline {
 public:
  Pipeline();
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;
  [[nodiscard]] PipelineStatus init(const PipelineConfig& cfg);
  // now_us: optional monotonic clock for per-stage times (nullptr = no timing).
  void step(const FrameIn& in, PipelineOutput& out, std::uint64_t (*now_us)() = nullptr);
  void relearn_background();
  // For evaluation tools: the next step() takes these person candidates (copied; beyond
  // kMaxMeasurements they are dropped and counted in dropped_measurements) in place of the vision
  // front end's. The backgrounds still learn (learning still gates tracking); shadow, stereo and
  // labeling are skipped for that frame. n < 0 cancels.
  void override_measurements(const Measurement* m, int n);
  // End of a recording: fills out.events with the crossings still pending (Counter::flush) and
  // nothing else; the tracks are retired. For replays; a live appliance never calls it.
  void finish(PipelineOutput& out);
  void reset_tracks();  // after a camera reconnect: tracks restart, counts are the app's
  const PipelineConfig& config() const;
  // Views of the last frame's intermediate images (valid until the next step()).
  ImageView<const std::uint16_t> disparity_q4() const;  // 1/16 px, 0 = none
  // The learned background's own disparity (matched when learning last ended; empty before).
  ImageView<const std::uint16_t> background_disparity_q4() const;
  ImageView<const std::uint8_t> labels_left() const;    // CDnet labels: 0, 50 shadow, 255 foreground
  PipelineDiagnostics diagnostics() const;
  // The last frame's person candidates (after the 3D size filter), for tools.
  int measurements(const Measurement** out) const;
  // The last frame's regions after merging (before the size filter), for tools.
  int regions(const Region** out) const;
  const StereoGeometry& geometry() const;

 private:
  std::unique_ptr<PipelineImpl> impl_;
};

}  // namespace hc::fw
