// firmware/src/pipeline.cpp — wires the vision stages for one frame: background, shadow, subtraction
// stereo, labeling and 3D measurement, EKF tracking, counting.
#include "firmware/pipeline.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/region_colour.hpp"
#include "firmware/tracker.hpp"

namespace hc::fw {

class PipelineImpl {
 public:
  PipelineConfig cfg;
  std::uint32_t frame = 0;
  StereoGeometry geo;
  BackgroundModel bg_left, bg_right;
  ShadowDetector shadow_left, shadow_right;
  StereoMatcher stereo;
  Labeler labeler;
  Tracker tracker;
  Counter counter;
  StaticImage<std::uint8_t, hc::cap::kMaxWidth, hc::cap::kMaxHeight> gray_left, gray_right, mask_left, mask_right;
  StaticImage<std::uint8_t, hc::cap::kMaxWidth, hc::cap::kMaxHeight> depth_drop;  // drop_background_depth's record
  StaticImage<std::uint16_t, hc::cap::kMaxWidth, hc::cap::kMaxHeight> disparity_q4, bg_disparity_q4;
  bool bg_disparity_valid = false;   // matched since learning last ended
  std::uint32_t bg_depth_dropped = 0;
  std::uint32_t ghost_regions = 0;  // since init
  std::uint32_t vacated_places = 0;  // since init: of them, places someone left (is_vacated_place)
  std::uint32_t guided_cuts = 0;    // candidates cut between tracks (guided_split.hpp), since init
  GhostPlaces ghost_places;
  GhostPlaces vacated_spots{false};  // the vacated places' own table: anchored where first seen
  Region regions[hc::cap::kMaxRegions];
  Measurement meas[hc::cap::kMaxMeasurements];
  int n_regions = 0, n_merged = 0, n_meas = 0;
  int n_override = -1;  // >= 0: the next step() uses meas[0..n_override) as given (override_measurements)
  std::uint32_t override_dropped = 0;
};

Pipeline::Pipeline() = default;
Pipeline::~Pipeline() = default;

namespace {
// Configuration time (floating point): the floor plane through a count line's p0, p1 and in-side
// point gives the world's up direction in the camera frame (pointing toward the camera's side).
void set_up_from_floor(const CountLineDef& l, LabelParams& lp) {
  const double a[3] = {double(l.p1.x_mm - l.p0.x_mm), double(l.p1.y_mm - l.p0.y_mm), double(l.p1.z_mm - l.p0.z_mm)};
  const double b[3] = {double(l.in_side.x_mm - l.p0.x_mm), double(l.in_side.y_mm - l.p0.y_mm),
                       double(l.in_side.z_mm - l.p0.z_mm)};
  double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (len < 1e-6) return;
  // The camera (origin) is above the floor: up points from p0 toward it.
  const double side = -(n[0] * l.p0.x_mm + n[1] * l.p0.y_mm + n[2] * l.p0.z_mm);
  const double sgn = side >= 0 ? 1.0 : -1.0;
  for (int k = 0; k < 3; ++k) lp.up_q12[k] = static_cast<std::int32_t>(std::lround(sgn * 4096.0 * n[k] / len));
}

// Regions that are the background surface lit again, or a place someone who was learned into the
// background has left (ghost.hpp), seen so at one place for long enough, are dropped and their
// pixels taken into both backgrounds. After a vacated place the background's disparity is matched
// again, full-frame, on the next frame (it held the person's depth there).
void drop_ghost_regions(PipelineImpl& p, const FrameIn& in) {
  // Vacated places found this frame, taken in after the loop (the depth test's record is read for
  // every region first). When full, a further one waits: its region is kept and judged next frame.
  constexpr int kMaxVacated = 4;
  PixelBox vacated_at[kMaxVacated];
  int vacated_d_px[kMaxVacated], n_vacated = 0;
  int kept = 0;
  p.ghost_places.begin_frame();
  p.vacated_spots.begin_frame();
  for (int i = 0; i < p.n_regions; ++i) {
    const Region r = p.regions[i];
    if (r.n_px < p.cfg.label.min_region_px) {
      p.regions[kept++] = r;
      continue;
    }
    // A person's size at the region's depth, px = mm * d / b.
    const auto px = [&](int mm) { return static_cast<int>(std::int64_t{mm} * r.disparity_q8 / std::max<std::int64_t>(1, p.geo.baseline_q8)); };
    const int win_w = px(p.cfg.ghost.vacated_width_mm), win_h = px(p.cfg.ghost.vacated_height_mm);
    const bool vacated = n_vacated < kMaxVacated &&
                         is_vacated_place(p.disparity_q4.view(), p.bg_disparity_q4.view(), p.depth_drop.view(), r,
                                          win_w, win_h, p.cfg.ghost) &&
                         p.vacated_spots.confirm(r, p.cfg.ghost.frames);
    if (vacated || (is_revealed_surface(in.left, p.bg_left.background(), p.disparity_q4.view(), p.bg_disparity_q4.view(),
                                        r, p.cfg.ghost) &&
                    p.ghost_places.confirm(r, p.cfg.ghost.frames))) {
      p.bg_left.absorb(in.left, p.mask_left.view(), r.min_u, r.min_v, r.max_u, r.max_v);
      const int d_px = (r.disparity_q8 + 128) >> 8;  // the same patch in the right image
      if (vacated) {
        vacated_at[n_vacated] = vacated_window(r, win_w, win_h, p.cfg.width, p.cfg.height);
        vacated_d_px[n_vacated++] = d_px;
      } else {
        p.bg_right.absorb(in.right, p.mask_right.view(), r.min_u - d_px - 1, r.min_v, r.max_u - d_px + 1, r.max_v);
      }
      ++p.ghost_regions;
      continue;
    }
    p.regions[kept++] = r;
  }
  p.ghost_places.end_frame();
  p.vacated_spots.end_frame();
  p.n_regions = kept;
  // The place around each: in the left image the window's foreground that the depth test dropped
  // or that has no disparity (what kept a disparity there is somebody else, passing); in the right
  // image the window's foreground, from the region's disparity to the learned person's (up to
  // surface_pct more: the most a learned person differs from the surface they hid and the matcher
  // would still have paired them).
  for (int k = 0; k < n_vacated; ++k) {
    const PixelBox& b = vacated_at[k];
    for (int y = b.y0; y <= b.y1; ++y) {
      std::uint8_t* m = p.depth_drop.view().row(y);
      const std::uint16_t* d = p.disparity_q4.view().row(y);
      for (int x = b.x0; x <= b.x1; ++x)
        if (d[x] == 0 && m[x] == kDepthKept) m[x] = kDepthOnSurface;  // the record is not read again this frame
    }
    p.bg_left.absorb(in.left, p.mask_left.view(), b.x0, b.y0, b.x1, b.y1, p.depth_drop.view());
    const int d_px = vacated_d_px[k];
    const int pad = std::max(1, (d_px * p.cfg.ghost.surface_pct + 99) / 100);
    p.bg_right.absorb(in.right, p.mask_right.view(), b.x0 - d_px - pad, b.y0, b.x1 - d_px + 1, b.y1);
    ++p.vacated_places;
    p.bg_disparity_valid = false;  // matched again, full-frame, at the start of the next frame
  }
}
}  // namespace

PipelineStatus Pipeline::init(const PipelineConfig& cfg) {
  if (cfg.width <= 0 || cfg.height <= 0 || cfg.focal_px <= 0 || cfg.baseline_mm <= 0) return PipelineStatus::bad_geometry;
  if (cfg.width > hc::cap::kMaxWidth || cfg.height > hc::cap::kMaxHeight) return PipelineStatus::too_large;
  if (cfg.max_disparity <= 0 || cfg.max_disparity > hc::cap::kMaxDisparity) return PipelineStatus::bad_parameter;
  if (cfg.channels != 1 && cfg.channels != 3) return PipelineStatus::bad_parameter;
  if (cfg.n_lines < 0 || cfg.n_lines > hc::cap::kMaxLines || cfg.n_zones < 0 || cfg.n_zones > hc::cap::kMaxZones)
    return PipelineStatus::too_large;
  auto impl = std::make_unique<PipelineImpl>();
  PipelineImpl& p = *impl;
  p.cfg = cfg;
  p.cfg.stereo.max_disparity = cfg.max_disparity;
  p.geo = StereoGeometry::make(cfg.baseline_mm, cfg.focal_px, cfg.cx_px, cfg.cy_px);
  if (cfg.n_lines > 0) {
    set_up_from_floor(cfg.lines[0], p.cfg.label);
    for (int k = 0; k < 3; ++k) p.cfg.track.up_q12[k] = p.cfg.label.up_q12[k];
    set_floor_forward(p.cfg.label.up_q12, p.cfg.split);
  }
  p.cfg.label.image_height = cfg.height;
  p.cfg.label.border_rows = p.cfg.stereo.block_radius;
  if (cfg.bg_depth_max_range_mm > 0)  // disparity of the farthest background the depth test judges
    p.cfg.bg_depth.min_background_q4 =
        static_cast<int>(std::lround(16.0 * cfg.focal_px * cfg.baseline_mm / cfg.bg_depth_max_range_mm));
  const int w = cfg.width, h = cfg.height;
  if (!p.bg_left.init(w, h, cfg.channels, cfg.background) || !p.bg_right.init(w, h, cfg.channels, cfg.background))
    return PipelineStatus::bad_parameter;
  if (!p.shadow_left.init(w, h, cfg.channels, cfg.shadow) || !p.shadow_right.init(w, h, cfg.channels, cfg.shadow))
    return PipelineStatus::bad_parameter;
  if (!p.stereo.init(w, h, p.cfg.stereo)) return PipelineStatus::bad_parameter;
  if (!p.labeler.init(w, h, p.cfg.label)) return PipelineStatus::bad_parameter;
  // fps 0 = "as fast as the source delivers": the tracker's per-frame noise then assumes 30 frames/s.
  if (!p.tracker.init(p.cfg.track, p.geo, cfg.fps > 0 ? cfg.fps : 30.0)) return PipelineStatus::bad_parameter;
  // Configuration time: the pickup speed in mm per frame x 16.
  const auto pickup_q4 = static_cast<std::int32_t>(std::lround(cfg.count_pickup_speed_mm_s * 16.0 / (cfg.fps > 0 ? cfg.fps : 30.0)));
  if (cfg.count_pickup_speed_mm_s < 0 || cfg.count_margin_mm < 0) return PipelineStatus::bad_parameter;
  // The counter's band is the line's hysteresis plus count_margin_mm (the truth's is the line's).
  CountLineDef count_lines[hc::cap::kMaxLines];
  for (int i = 0; i < cfg.n_lines; ++i) {
    count_lines[i] = cfg.lines[i];
    count_lines[i].hysteresis_mm += cfg.count_margin_mm;
  }
  if (!p.counter.init(count_lines, cfg.n_lines, cfg.zones, cfg.n_zones, cfg.count_confirm_frames, pickup_q4))
    return PipelineStatus::bad_geometry;
  if (!p.gray_left.resize(w, h) || !p.gray_right.resize(w, h) || !p.mask_left.resize(w, h) ||
      !p.mask_right.resize(w, h) || !p.disparity_q4.resize(w, h) || !p.bg_disparity_q4.resize(w, h) ||
      !p.depth_drop.resize(w, h))
    return PipelineStatus::too_large;
  impl_ = std::move(impl);
  return PipelineStatus::ok;
}

void Pipeline::step(const FrameIn& in, PipelineOutput& out, std::uint64_t (*now_us)()) {
  PipelineImpl& p = *impl_;
  const auto now = [now_us]() -> std::uint64_t { return now_us ? now_us() : 0; };
  const auto us = [](std::uint64_t a, std::uint64_t b) { return static_cast<std::uint32_t>(b - a); };
  out.frame = ++p.frame;
  out.n_tracks = 0;
  out.people_tracked = 0;
  out.n_events = 0;
  out.n_zones = p.cfg.n_zones;
  for (auto& z : out.zone_occupancy) z = 0;
  out.dropped_measurements = 0;
  out.times = StageTimes{};
  const bool ok_in = in.left.valid() && in.right.valid() && in.left.width == p.cfg.width &&
                     in.left.height == p.cfg.height && in.right.width == p.cfg.width &&
                     in.right.height == p.cfg.height && in.left.channels == p.cfg.channels &&
                     in.right.channels == p.cfg.channels;

  const std::uint64_t t0 = now();
  const bool overridden = p.n_override >= 0;
  p.n_regions = p.n_merged = p.n_meas = 0;
  if (ok_in) {
    p.bg_left.apply(in.left, p.mask_left.view());
    p.bg_right.apply(in.right, p.mask_right.view());
  }
  const std::uint64_t t1 = now();
  out.background_learning = p.bg_left.learning() || p.bg_right.learning();
  out.foreground_px = ok_in ? p.bg_left.foreground_px() : 0;
  const bool vision = ok_in && !out.background_learning && !overridden;
  if (vision) {
    p.shadow_left.apply(in.left, p.bg_left.background(), p.mask_left.view());
    p.shadow_right.apply(in.right, p.bg_right.background(), p.mask_right.view());
  }
  const std::uint64_t t2 = now();
  if (out.background_learning) {
    p.bg_disparity_valid = false;
    p.ghost_places.clear();  // places judged against the old background mean nothing now
    p.vacated_spots.clear();
  }
  if (vision && p.cfg.bg_depth.enabled && !p.bg_disparity_valid) {
    // Learning has just ended: match the learned backgrounds full-frame once (a slow frame, rare).
    to_gray(p.bg_left.background(), p.gray_left.view());
    to_gray(p.bg_right.background(), p.gray_right.view());
    p.stereo.compute(p.gray_left.view(), p.gray_right.view(), {}, {}, p.bg_disparity_q4.view());
    refine_subpixel(p.gray_left.view(), p.gray_right.view(), p.bg_disparity_q4.view(), p.cfg.subpixel);
    p.bg_disparity_valid = true;
  }
  if (vision) {
    to_gray(in.left, p.gray_left.view());
    to_gray(in.right, p.gray_right.view());
    p.stereo.compute(p.gray_left.view(), p.gray_right.view(), p.mask_left.view(), p.mask_right.view(),
                     p.disparity_q4.view());
    // Per-pixel sub-pixel only where the background depth test could go either way (regions get
    // their own disparity from refine_disparity_q8); everywhere when that test is off.
    if (p.cfg.bg_depth.enabled)
      refine_subpixel(p.gray_left.view(), p.gray_right.view(), p.disparity_q4.view(), p.cfg.subpixel,
                      p.bg_disparity_q4.view(), 16);
    else
      refine_subpixel(p.gray_left.view(), p.gray_right.view(), p.disparity_q4.view(), p.cfg.subpixel);
    if (p.cfg.bg_depth.enabled)
      // The per-pixel record only when the vacated-place test will read it (ghost.hpp).
      p.bg_depth_dropped = drop_background_depth(
          p.disparity_q4.view(), p.bg_disparity_q4.view(), p.cfg.bg_depth,
          p.cfg.ghost.enabled && p.cfg.ghost.vacated_max_kept_pct > 0 ? p.depth_drop.view() : ImageView<std::uint8_t>{},
          p.cfg.ghost.behind_q4);
  }
  const std::uint64_t t3 = now();
  if (vision) {
    p.n_regions = p.labeler.label(p.disparity_q4.view(), p.regions, hc::cap::kMaxRegions);
    p.n_regions = split_wide_regions(p.geo, p.disparity_q4.view(), p.cfg.split, p.regions, p.n_regions, hc::cap::kMaxRegions);
    p.n_regions = split_depth_layers(p.geo, p.disparity_q4.view(), p.cfg.split, p.regions, p.n_regions, hc::cap::kMaxRegions);
    p.n_regions = split_depth_sides(p.geo, p.disparity_q4.view(), p.cfg.split, p.regions, p.n_regions, hc::cap::kMaxRegions);
    if (p.cfg.refine.iterations > 0)
      for (int i = 0; i < p.n_regions; ++i)
        p.regions[i].disparity_q8 = refine_disparity_q8(p.gray_left.view(), p.gray_right.view(), p.disparity_q4.view(),
                                                        p.regions[i], p.cfg.refine);
    if (p.cfg.ghost.enabled && p.cfg.bg_depth.enabled && p.bg_disparity_valid) drop_ghost_regions(p, in);
    p.n_meas = measure_regions(p.geo, p.cfg.label, p.regions, p.n_regions, p.meas, hc::cap::kMaxMeasurements,
                               &out.dropped_measurements, &p.n_merged);
    // The tracks' predictions only when some candidate is wide enough for the guided cut (most frames have none).
    const bool wide = p.cfg.guided.enabled &&
                      std::any_of(p.meas, p.meas + p.n_meas,
                                  [&](const Measurement& m) { return m.width_mm >= p.cfg.guided.min_width_mm; });
    if (wide) {
      TrackPrediction pred[hc::cap::kMaxTracks];
      const int n_pred = p.tracker.predictions(pred, hc::cap::kMaxTracks, p.cfg.guided.max_misses);
      p.n_meas = split_by_tracks(p.geo, p.cfg.label, p.cfg.guided, p.disparity_q4.view(), pred, n_pred, p.meas,
                                 p.n_meas, hc::cap::kMaxMeasurements, &p.guided_cuts);
    }
    if (p.cfg.track.colour_sigma > 0)
      for (int i = 0; i < p.n_meas; ++i) region_colour(in.left, p.disparity_q4.view(), p.meas[i]);
  }
  if (overridden) {
    if (ok_in && !out.background_learning) {
      p.n_meas = p.n_override;
      out.dropped_measurements = p.override_dropped;
    }
    p.n_override = -1;
  }
  const std::uint64_t t4 = now();
  p.tracker.step(p.meas, p.n_meas);
  const std::uint64_t t5 = now();

  p.counter.begin_frame();
  for (int i = 0; i < Tracker::capacity(); ++i) {
    const Track& t = p.tracker.track(i);
    if (!t.used) continue;
    TrackReport& r = out.tracks[out.n_tracks++];
    r = TrackReport{};
    r.id = t.id;
    r.pos = t.position_mm();
    r.height_mm = t.height_mm;
    const EkfMeas<Q24> uvd = ekf_project(p.tracker.model(), t.ekf);
    r.u_px = static_cast<std::int16_t>(uvd.u.round_int());
    r.v_px = static_cast<std::int16_t>(uvd.v.round_int());
    r.disparity_q4 = static_cast<std::int32_t>(uvd.d.raw >> (Q24::kFracBits - 4));
    r.confirmed = t.confirmed;
    r.misses = t.misses;
    if (!t.confirmed) continue;
    r.reported = t.misses <= p.cfg.report_misses;
    ++out.people_tracked;
    Counter::Crossing cr[hc::cap::kMaxLines];
    const Vec3Mm vel_q4{static_cast<std::int32_t>(t.ekf.x[1].raw >> (Q24::kFracBits - 4)),
                        static_cast<std::int32_t>(t.ekf.x[3].raw >> (Q24::kFracBits - 4)),
                        static_cast<std::int32_t>(t.ekf.x[5].raw >> (Q24::kFracBits - 4))};
    const int n = p.counter.observe(i, t.id, r.pos, t.head_mm, cr, hc::cap::kMaxLines, t.updated, &vel_q4);
    for (int k = 0; k < n && out.n_events < kMaxEventsPerFrame; ++k) {
      CrossingEvent& e = out.events[out.n_events++];
      e.line = cr[k].line;
      e.direction = cr[k].in ? Direction::in : Direction::out;
      e.track_id = t.id;
    }
    for (int z = 0; z < p.cfg.n_zones; ++z)
      if (Counter::in_zone(p.cfg.zones[z], r.pos)) ++out.zone_occupancy[z];
  }
  {
    Counter::Crossing cr[hc::cap::kMaxLines];
    std::uint32_t ids[hc::cap::kMaxLines];
    // Late crossings that do not fit this frame's events stay pending in the counter for the next.
    const int room = std::min(hc::cap::kMaxLines, kMaxEventsPerFrame - out.n_events);
    const int n = p.counter.end_frame(cr, ids, room);
    for (int k = 0; k < n; ++k) {
      CrossingEvent& e = out.events[out.n_events++];
      e.line = cr[k].line;
      e.direction = cr[k].in ? Direction::in : Direction::out;
      e.track_id = ids[k];
    }
  }
  const std::uint64_t t6 = now();
  if (now_us) {
    out.times.background_us = us(t0, t1);
    out.times.shadow_us = us(t1, t2);
    out.times.stereo_us = us(t2, t3);
    out.times.label_us = us(t3, t4);
    out.times.track_us = us(t4, t5);
    out.times.count_us = us(t5, t6);
  }
}

void Pipeline::finish(PipelineOutput& out) {
  out = PipelineOutput{};
  if (!impl_) return;
  Counter::Crossing cr[kMaxEventsPerFrame];
  std::uint32_t ids[kMaxEventsPerFrame];
  const int n = impl_->counter.flush(cr, ids, kMaxEventsPerFrame);
  for (int k = 0; k < n; ++k) {
    CrossingEvent& e = out.events[out.n_events++];
    e.line = cr[k].line;
    e.direction = cr[k].in ? Direction::in : Direction::out;
    e.track_id = ids[k];
  }
}

void Pipeline::relearn_background() {
  if (!impl_) return;
  impl_->bg_left.relearn();
  impl_->bg_right.relearn();
}

void Pipeline::override_measurements(const Measurement* m, int n) {
  if (!impl_) return;
  PipelineImpl& p = *impl_;
  if (n < 0 || m == nullptr) {
    p.n_override = -1;
    return;
  }
  p.n_override = std::min(n, hc::cap::kMaxMeasurements);
  p.override_dropped = static_cast<std::uint32_t>(n - p.n_override);
  for (int i = 0; i < p.n_override; ++i) p.meas[i] = m[i];  // step() skips the stages that would write them
}

void Pipeline::reset_tracks() {
  if (!impl_) return;
  impl_->tracker.reset();
  impl_->counter.reset();
}

const PipelineConfig& Pipeline::config() const { return impl_->cfg; }
ImageView<const std::uint16_t> Pipeline::disparity_q4() const { return impl_->disparity_q4.view(); }
ImageView<const std::uint16_t> Pipeline::background_disparity_q4() const {
  if (!impl_->bg_disparity_valid) return {};
  return impl_->bg_disparity_q4.view();
}
ImageView<const std::uint8_t> Pipeline::labels_left() const { return impl_->mask_left.view(); }
int Pipeline::measurements(const Measurement** out) const {
  *out = impl_->meas;
  return impl_->n_meas;
}
int Pipeline::regions(const Region** out) const {
  *out = impl_->regions;
  return impl_->n_merged;
}
const StereoGeometry& Pipeline::geometry() const { return impl_->geo; }
PipelineDiagnostics Pipeline::diagnostics() const {
  PipelineDiagnostics d;
  const PipelineImpl& p = *impl_;
  d.regions = p.n_regions;
  d.measurements = p.n_meas;
  d.label_overflow_px = p.labeler.overflow_px();
  d.dropped_regions = p.labeler.dropped_regions();
  d.bg_depth_dropped_px = p.bg_depth_dropped;
  d.track_table_full = p.tracker.table_full();
  d.ambiguous_updates = p.tracker.ambiguous();
  d.bad_covariance = p.tracker.bad_covariance();
  d.handovers = p.counter.handovers();
  d.reidentified = p.tracker.reidentified();
  d.pending_dropped = p.counter.pending_dropped();
  d.ghost_regions = p.ghost_regions;
  d.vacated_places = p.vacated_places;
  d.guided_cuts = p.guided_cuts;
  return d;
}

}  // namespace hc::fw
