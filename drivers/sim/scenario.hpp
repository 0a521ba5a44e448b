// drivers/sim/scenario.hpp — a simulator scenario (docs/sim.md): image geometry, mount, people, light, lines, zones.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace hc::drivers::sim {

// World frame of the atrium (configuration only): X right (= camera x), Y forward and horizontal
// from the point under the camera, Z up from the ground floor; millimetres.
struct FloorPoint {
  double x_mm = 0, y_mm = 0;
};

// A count line given on the floor; the simulator turns it into camera-frame p0/p1/in_side.
struct ScenarioLine {
  std::string name;
  FloorPoint from, to;
  bool in_left = true;  // "in" side: left of from->to seen from above (in_side = left) or right
  int hysteresis_mm = 300;
  int min_height_mm = 0;
};

// A zone given as a floor rectangle; the simulator turns it into the camera-frame axis-aligned box
// enclosing the rectangle from its floor up to 2.2 m above it.
struct ScenarioZone {
  std::string name;
  double x0_mm = 0, y0_mm = 0, x1_mm = 0, y1_mm = 0;
};

struct GainStep {
  std::uint32_t frame = 0;
  double gain = 1;
};

struct Scenario {
  std::string name = "unnamed";
  // image geometry (used by `headcount sim`; the sim camera driver takes camera.* keys instead)
  int width = 640, height = 480;
  double fps = 30;
  double focal_px = 0;  // 0 = 513.5 * width / 640 (Bumblebee2 3.8 mm / 7.4 um, binned at 320)
  double cx = -1, cy = -1;  // -1 = image centre
  double baseline_mm = 120;
  std::uint32_t frames = 300;  // 0 = endless
  std::uint64_t seed = 1;
  // camera mount
  double mount_height_mm = 7500;  // above the ground floor
  double tilt_deg = 30;           // optical axis below horizontal
  // people
  double arrival_per_min = 20;
  int initial_people = 4;
  double route_weights[4] = {1, 1, 1, 0.5};  // ground_long, ground_cross, gallery, ramp
  double group_prob = 0.15;
  double dwell_prob = 0.1;
  double dwell_min_s = 2, dwell_max_s = 8;
  double uturn_prob = 0.05;
  // People keep out of each other's way (floor distances between centres, same floor; R is this):
  // behind someone walking the same way a step that would come closer than 2R is not taken (they
  // follow); walking towards someone both step aside (50 mm per frame) from 3R; where paths cross,
  // the one who arrived later waits rather than come closer than R; round someone standing, a
  // sidestep. 0 = off: people walk through each other (as before 2026-12-22).
  double personal_space_mm = 0;
  double speed_min_mps = 0.5, speed_max_mps = 2.0;
  double height_min_mm = 1000, height_max_mm = 2000;
  // light
  double sun_elevation_deg = 55, sun_azimuth_deg = 30;  // azimuth from +Y toward +X
  double sun_strength = 0.8, ambient = 0.35;
  double shadow_strength = 0.9;  // fraction of the sun a person blocks
  double shadow_softness_mm = 80;
  double drift = 0.04, drift_period_s = 90;  // slow illumination drift: relative amplitude, period
  std::vector<GainStep> gain_steps;
  double noise = 2.0;  // sensor noise, grey levels (about one standard deviation)
  std::string bayer;   // "" or RGGB/BGGR/GRBG/GBRG: `headcount sim` writes raw mosaics
  std::vector<ScenarioLine> lines;
  std::vector<ScenarioZone> zones;
};

// Parses scenario INI text (key = value, '#' comments; docs/sim.md lists every key). Unknown keys
// and malformed values are errors "ORIGIN:LINE: why". Allocates (configuration time).
bool parse_scenario(const std::string& text, const std::string& origin, Scenario& out, std::string& err);
bool load_scenario(const std::string& path, Scenario& out, std::string& err);
// Applies more scenario lines on top of `sc` (`headcount sim --set KEY=VALUE`), by the same rules;
// errors read "ORIGIN:LINE: why".
bool override_scenario(const std::string& text, const std::string& origin, Scenario& sc, std::string& err);

// The built-in scenario `camera.driver = sim` uses when sim.scenario is empty: an endless,
// moderately busy atrium on both floors with one line per floor and a zone on each.
const char* builtin_scenario_text();

}  // namespace hc::drivers::sim
