// app/config/keys_tracking.cpp — configuration keys for labeling, tracking, count lines and zones.
#include <cmath>
#include <cstring>

#include "config/keys.hpp"
#include "pipeline_config.hpp"

namespace hc::app {

// Count lines and zones (contract: the simulator's site.conf writes these; see firmware/counting.hpp).
static const KeyDesc kTrackingKeys[] = {
    {"line.*.p0_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr,
     "count line start point x,y,z in the camera frame, mm"},
    {"line.*.p1_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr, "count line end point x,y,z, mm"},
    {"line.*.in_side_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr,
     "a point on the floor on the line's 'in' side, mm (with p0, p1 it fixes the floor plane)"},
    {"line.*.hysteresis_mm", KeyType::integer, "300", 0, 5000, nullptr,
     "distance past the line before a crossing counts, mm"},
    {"line.*.min_height_mm", KeyType::integer, "0", 0, 3000, nullptr,
     "people shorter than this are not counted on this line; 0 = everyone"},
    {"zone.*.min_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr, "zone box minimum corner x,y,z, camera frame, mm"},
    {"zone.*.max_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr, "zone box maximum corner x,y,z, mm"},
    // Labeling (firmware/labeling.hpp).
    {"vision.label.disparity_step_px", KeyType::real, "1.0", 0, 16, nullptr,
     "neighbouring pixels join one region only if their disparities differ by at most this, px (1/16 px steps)"},
    {"vision.label.min_fragment_px", KeyType::integer, "8", 1, 100000, nullptr,
     "connected regions with fewer disparity pixels are dropped before merging, pixels"},
    {"vision.label.min_region_px", KeyType::integer, "40", 1, 100000, nullptr,
     "person candidates (fragments merged) with fewer disparity pixels are noise, pixels"},
    {"vision.label.merge_mm", KeyType::integer, "500", 0, 5000, nullptr,
     "fragments closer than this horizontally (across the floor plane of the first count line), in overlapping image columns, are one person, mm (0 = off)"},
    {"vision.track.guided_split", KeyType::boolean, "true", 0, 0, nullptr,
     "a candidate that holds the predictions of two or more confirmed tracks side by side is cut between them (firmware/guided_split.hpp)"},
    {"vision.track.guided_min_width_mm", KeyType::integer, "650", 0, 10000, nullptr,
     "the guided cut only tries candidates at least this wide (3D, box at its depth): one person is narrower, mm"},
    {"vision.track.guided_min_separation_mm", KeyType::integer, "300", 0, 10000, nullptr,
     "track predictions nearer each other than this across the image, at the candidate's depth, stand for one person in the guided cut, mm"},
    {"vision.track.guided_max_misses", KeyType::integer, "5", 0, 1000, nullptr,
     "tracks predicted only for more frames than this do not guide a cut, frames"},
    {"vision.label.min_height_mm", KeyType::integer, "600", 0, 5000, nullptr,
     "smallest height of a person region (image box at its depth, foreshortened by the tilt: a 1 m child ~850), mm"},
    {"vision.label.cut_min_height_mm", KeyType::integer, "450", 0, 5000, nullptr,
     "smallest height of a region whose box reaches the top or bottom rows the matcher sees (within its window radius of the image border): a person the border cuts shows only part of their height, mm"},
    {"vision.label.max_height_mm", KeyType::integer, "2300", 0, 10000, nullptr,
     "largest 3D height of a person region, mm"},
    {"vision.label.min_width_mm", KeyType::integer, "150", 0, 5000, nullptr,
     "smallest 3D width of a person region (a small far person's visible width is ~230), mm"},
    {"vision.label.max_width_mm", KeyType::integer, "1500", 0, 10000, nullptr,
     "largest 3D width of a region still taken as a person (a group side by side is one region), mm"},
    {"vision.label.split_width_mm", KeyType::integer, "850", 0, 10000, nullptr,
     "regions wider than this are several people side by side: cut at the valleys of the column profile, mm (0 = never)"},
    {"vision.label.person_width_mm", KeyType::integer, "550", 100, 2000, nullptr,
     "width one piece of a split region stands for, mm"},
    {"vision.label.split_depth_mm", KeyType::integer, "600", 0, 10000, nullptr,
     "a region whose upper rows are farther than its lower rows by more than this, measured along the floor (the first count line's floor plane), is a person behind another: cut where the two depths separate best, mm (0 = never)"},
    {"vision.label.side_depth_mm", KeyType::integer, "600", 0, 10000, nullptr,
     "a region whose left and right columns differ in depth by more than this is two people side by side, one partly in front: cut at the column where the two depths separate best, mm (0 = never)"},
    {"vision.label.side_min_step_px", KeyType::real, "0.375", 0, 16, nullptr,
     "... and whose two parts differ in disparity by at least this (far away one person's halves differ by 0.2-0.3 px), px"},
    // Region disparity refinement (firmware/refine.hpp).
    {"vision.refine.iterations", KeyType::integer, "4", 0, 20, nullptr,
     "Gauss-Newton steps that re-estimate each region's disparity from the grey images (0 = off: the mean of its pixels)"},
    {"vision.refine.max_residual", KeyType::integer, "48", 1, 255, nullptr,
     "pixels whose left/right grey levels differ by more than this are left out of the refinement, grey levels"},
    // EKF tracking (firmware/tracker.hpp).
    {"vision.track.birth_hits", KeyType::integer, "3", 1, 100, nullptr,
     "measurement updates before a new track is confirmed (and counted), frames"},
    {"vision.track.death_misses", KeyType::integer, "10", 1, 1000, nullptr,
     "frames a confirmed track is predicted without a measurement before it is dropped"},
    {"vision.track.tentative_misses", KeyType::integer, "2", 1, 100, nullptr,
     "misses that drop a track not yet confirmed, frames"},
    {"vision.track.gate_sigma", KeyType::real, "3.0", 0.5, 20, nullptr,
     "association gate: Mahalanobis distance of (u, v, d) from the prediction, sigmas"},
    {"vision.track.birth_gate_sigma", KeyType::real, "5.0", 0.5, 40, nullptr,
     "no new track starts from a measurement within this Mahalanobis distance of a live track's prediction (its fragments, or two people merged), sigmas"},
    {"vision.track.gate_mm", KeyType::integer, "1500", 0, 100000, nullptr,
     "a track takes no measurement farther than this 3D distance from its predicted position, however wide its Mahalanobis gate has grown while coasting, mm (0 = the Mahalanobis gate alone)"},
    {"vision.track.accel_sigma_mm_s2", KeyType::integer, "3000", 10, 100000, nullptr,
     "process noise: random acceleration of a walking person, mm/s^2"},
    {"vision.track.meas_sigma_uv_px", KeyType::real, "3.0", 0.0625, 100, nullptr,
     "measurement noise of a region's centre of gravity u, v, px"},
    {"vision.track.meas_sigma_d_px", KeyType::real, "0.25", 0.0625, 16, nullptr,
     "measurement noise of a region's mean disparity, px"},
    {"vision.track.init_speed_sigma_mm_s", KeyType::integer, "1500", 10, 20000, nullptr,
     "velocity uncertainty of a newly seen person, mm/s"},
    {"vision.track.reid_frames", KeyType::integer, "30", 0, 10000, nullptr,
     "a track given up (death_misses) keeps its id this long: a new track confirmed where it would be by now takes that id, frames (0 = off)"},
    {"vision.track.reid_mm", KeyType::integer, "1200", 0, 5000, nullptr,
     "how near a new track must be to where a given-up track would be by now (its last position moved on at its velocity) to take its id, mm"},
    {"vision.track.birth_gate_measured_only", KeyType::boolean, "false", 0, 0, nullptr,
     "the birth gate (birth_gate_sigma) holds off new tracks only near a track measured this frame; beside a track that found nothing within its gate, a new track may start (and take-over joins it to that track)"},
    {"vision.track.takeover_mm", KeyType::integer, "0", 0, 5000, nullptr,
     "a track confirmed this near where a coasting track may be (from where it was last measured to its prediction now), born after that track's last measurement and with no other confirmed track as near (a crowd), continues it: same id and row (a person who turned back out of the filter's gate keeps their track), mm (0 = off)"},
    {"vision.track.colour_sigma", KeyType::integer, "16", 0, 255, nullptr,
     "a person's mean colour may change by about this much between frames; colour distance in these units joins the assignment cost, grey levels (0 = position only)"},
    {"vision.track.coast_on_floor", KeyType::boolean, "true", 0, 0, nullptr,
     "a track predicted only (no measurement this frame) loses the up-down part of its velocity, along the floor plane of the first count line: people walk on the floor"},
    {"vision.track.report_misses", KeyType::integer, "5", 0, 1000, nullptr,
     "a confirmed track predicted only (no measurement) for more frames than this is still tracked, counts crossings and stays in people tracked and zone occupancy, but its position is not reported (Modbus track rows, replay --tracks, eval), frames"},
    {"vision.count.confirm_frames", KeyType::integer, "1", 1, 255, nullptr,
     "a crossing is counted once the track has been measured past the line's band on the new side on this many frames (the crossing frame is the first); coming back first counts nothing, frames"},
    {"vision.count.margin_mm", KeyType::integer, "50", 0, 2000, nullptr,
     "a track must be this much farther past a line than the line's hysteresis_mm to change side: a person lingering just inside the band is not counted because of the track's depth error, mm"},
    {"vision.count.pickup_speed_mm_s", KeyType::integer, "300", 0, 10000, nullptr,
     "a track first seen inside a line's band while walking across the line at least this fast takes the side it walks away from (it is crossing), not the side it is on; walking along the line (over 60 deg from its normal) at least this fast, no side (where it came from is unknown); 0 = off, mm/s"},
    {"vision.track.min_z_mm", KeyType::integer, "300", 50, 100000, nullptr,
     "nearest valid distance from the camera; tracks predicted closer are dropped, mm"},
};

std::span<const KeyDesc> tracking_keys() { return kTrackingKeys; }

namespace {
fw::Vec3Mm to_mm(const Vec3& v) {
  return {static_cast<std::int32_t>(std::lround(v.x)), static_cast<std::int32_t>(std::lround(v.y)),
          static_cast<std::int32_t>(std::lround(v.z))};
}
bool copy_name(const std::string& kind, const std::string& name, char (&dst)[fw::kNameCapacity], std::string& err) {
  if (name.empty() || name.size() >= sizeof(dst)) {
    err = kind + " name '" + name + "' must be 1.." + std::to_string(sizeof(dst) - 1) + " characters";
    return false;
  }
  std::memcpy(dst, name.c_str(), name.size() + 1);
  return true;
}
int as_int(const Config& cfg, const char* key) { return static_cast<int>(cfg.get_int(key)); }
}  // namespace

bool apply_tracking_keys(const Config& cfg, fw::PipelineConfig& out, std::string& err) {
  const std::vector<std::string> lines = cfg.instances("line");
  if (static_cast<int>(lines.size()) > hc::cap::kMaxLines) {
    err = std::to_string(lines.size()) + " count lines configured; this board holds at most " +
          std::to_string(hc::cap::kMaxLines);
    return false;
  }
  out.n_lines = 0;
  for (const std::string& name : lines) {
    fw::CountLineDef& l = out.lines[out.n_lines];
    l = fw::CountLineDef{};
    if (!copy_name("line", name, l.name, err)) return false;
    const std::string k = "line." + name + ".";
    l.p0 = to_mm(cfg.get_vec3(k + "p0_mm"));
    l.p1 = to_mm(cfg.get_vec3(k + "p1_mm"));
    l.in_side = to_mm(cfg.get_vec3(k + "in_side_mm"));
    l.hysteresis_mm = static_cast<std::int32_t>(cfg.get_int(k + "hysteresis_mm"));
    l.min_height_mm = static_cast<std::int32_t>(cfg.get_int(k + "min_height_mm"));
    const std::int64_t dx = l.p1.x_mm - l.p0.x_mm, dy = l.p1.y_mm - l.p0.y_mm, dz = l.p1.z_mm - l.p0.z_mm;
    if (dx == 0 && dy == 0 && dz == 0) {
      err = "line '" + name + "': p0_mm and p1_mm are the same point";
      return false;
    }
    ++out.n_lines;
  }
  const std::vector<std::string> zones = cfg.instances("zone");
  if (static_cast<int>(zones.size()) > hc::cap::kMaxZones) {
    err = std::to_string(zones.size()) + " zones configured; this board holds at most " +
          std::to_string(hc::cap::kMaxZones);
    return false;
  }
  out.n_zones = 0;
  for (const std::string& name : zones) {
    fw::ZoneDef& z = out.zones[out.n_zones];
    z = fw::ZoneDef{};
    if (!copy_name("zone", name, z.name, err)) return false;
    z.min = to_mm(cfg.get_vec3("zone." + name + ".min_mm"));
    z.max = to_mm(cfg.get_vec3("zone." + name + ".max_mm"));
    if (z.min.x_mm > z.max.x_mm || z.min.y_mm > z.max.y_mm || z.min.z_mm > z.max.z_mm) {
      err = "zone '" + name + "': min_mm must not exceed max_mm on any axis";
      return false;
    }
    ++out.n_zones;
  }
  fw::LabelParams& lp = out.label;
  lp.disparity_step_q4 = static_cast<int>(std::lround(cfg.get_real("vision.label.disparity_step_px") * 16));
  lp.min_region_px = as_int(cfg, "vision.label.min_region_px");
  out.refine.iterations = as_int(cfg, "vision.refine.iterations");
  out.split.split_width_mm = as_int(cfg, "vision.label.split_width_mm");
  out.split.person_width_mm = as_int(cfg, "vision.label.person_width_mm");
  out.split.split_depth_mm = as_int(cfg, "vision.label.split_depth_mm");
  out.split.side_depth_mm = as_int(cfg, "vision.label.side_depth_mm");
  out.split.side_min_step_q4 = static_cast<int>(std::lround(cfg.get_real("vision.label.side_min_step_px") * 16));
  out.split.min_piece_px = as_int(cfg, "vision.label.min_region_px");
  out.refine.max_residual = as_int(cfg, "vision.refine.max_residual");
  lp.min_fragment_px = as_int(cfg, "vision.label.min_fragment_px");
  lp.merge_mm = as_int(cfg, "vision.label.merge_mm");
  out.guided.enabled = cfg.get_bool("vision.track.guided_split");
  out.guided.min_width_mm = as_int(cfg, "vision.track.guided_min_width_mm");
  out.guided.min_separation_mm = as_int(cfg, "vision.track.guided_min_separation_mm");
  out.guided.max_misses = as_int(cfg, "vision.track.guided_max_misses");
  lp.min_height_mm = as_int(cfg, "vision.label.min_height_mm");
  lp.cut_min_height_mm = as_int(cfg, "vision.label.cut_min_height_mm");
  lp.max_height_mm = as_int(cfg, "vision.label.max_height_mm");
  lp.min_width_mm = as_int(cfg, "vision.label.min_width_mm");
  lp.max_width_mm = as_int(cfg, "vision.label.max_width_mm");
  if (lp.min_height_mm > lp.max_height_mm || lp.cut_min_height_mm > lp.max_height_mm ||
      lp.min_width_mm > lp.max_width_mm) {
    err = "vision.label: a minimum size exceeds its maximum";
    return false;
  }
  fw::TrackParams& tp = out.track;
  tp.birth_hits = as_int(cfg, "vision.track.birth_hits");
  tp.death_misses = as_int(cfg, "vision.track.death_misses");
  tp.tentative_misses = as_int(cfg, "vision.track.tentative_misses");
  tp.gate_sigma_q8 = static_cast<int>(std::lround(cfg.get_real("vision.track.gate_sigma") * 256));
  tp.birth_gate_sigma_q8 = static_cast<int>(std::lround(cfg.get_real("vision.track.birth_gate_sigma") * 256));
  tp.gate_mm = as_int(cfg, "vision.track.gate_mm");
  tp.accel_sigma_mm_s2 = as_int(cfg, "vision.track.accel_sigma_mm_s2");
  tp.meas_sigma_uv_q4 = static_cast<int>(std::lround(cfg.get_real("vision.track.meas_sigma_uv_px") * 16));
  tp.meas_sigma_d_q4 = static_cast<int>(std::lround(cfg.get_real("vision.track.meas_sigma_d_px") * 16));
  tp.init_speed_sigma_mm_s = as_int(cfg, "vision.track.init_speed_sigma_mm_s");
  tp.min_z_mm = as_int(cfg, "vision.track.min_z_mm");
  tp.reid_frames = as_int(cfg, "vision.track.reid_frames");
  tp.reid_mm = as_int(cfg, "vision.track.reid_mm");
  out.track.colour_sigma = as_int(cfg, "vision.track.colour_sigma");
  out.track.coast_on_floor = cfg.get_bool("vision.track.coast_on_floor");
  out.track.takeover_mm = as_int(cfg, "vision.track.takeover_mm");
  out.track.birth_gate_measured_only = cfg.get_bool("vision.track.birth_gate_measured_only");
  out.count_confirm_frames = as_int(cfg, "vision.count.confirm_frames");
  out.count_margin_mm = as_int(cfg, "vision.count.margin_mm");
  out.report_misses = as_int(cfg, "vision.track.report_misses");
  out.count_pickup_speed_mm_s = as_int(cfg, "vision.count.pickup_speed_mm_s");
  return true;
}

}  // namespace hc::app
