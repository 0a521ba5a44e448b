// drivers/sim/scenario.cpp — the scenario INI parser and the built-in endless atrium scenario.
#include "sim/scenario.hpp"

#include "common/ini_lines.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hc::drivers::sim {
namespace {

// A finite number: strtod also takes "nan" and "inf", and NaN passes every range check below.
bool num(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0' && std::isfinite(v);
}

// "a,b,c" -> numbers; exactly `n` of them unless n == 0 (any count >= 1).
bool nums(const std::string& s, std::vector<double>& out, std::size_t n) {
  out.clear();
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, ',')) {
    double v = 0;
    if (!num(trim(cur), v)) return false;
    out.push_back(v);
  }
  return n == 0 ? !out.empty() : out.size() == n;
}

bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 23) return false;
  for (char c : n)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
      return false;
  return true;
}

ScenarioLine& line_named(Scenario& sc, const std::string& name) {
  for (auto& l : sc.lines)
    if (l.name == name) return l;
  sc.lines.push_back(ScenarioLine{});
  sc.lines.back().name = name;
  return sc.lines.back();
}

ScenarioZone& zone_named(Scenario& sc, const std::string& name) {
  for (auto& z : sc.zones)
    if (z.name == name) return z;
  sc.zones.push_back(ScenarioZone{});
  sc.zones.back().name = name;
  return sc.zones.back();
}

// Applies one key; false with `why` on error.
bool apply(Scenario& sc, const std::string& key, const std::string& val, std::string& why) {
  double v = 0;
  std::vector<double> vs;
  auto real = [&](double& dst, double lo, double hi) {
    if (!num(val, v) || v < lo || v > hi) {
      why = key + ": expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
      return false;
    }
    dst = v;
    return true;
  };
  auto range = [&](double& lo_dst, double& hi_dst, double lo, double hi) {
    if (!nums(val, vs, 2) || vs[0] < lo || vs[1] > hi || vs[0] > vs[1]) {
      why = key + ": expected MIN,MAX within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
      return false;
    }
    lo_dst = vs[0];
    hi_dst = vs[1];
    return true;
  };
  double tmp = 0;
  if (key == "name") {
    sc.name = val;
    return true;
  }
  if (key == "width" || key == "height") {
    if (!real(tmp, 16, 4096)) return false;
    (key == "width" ? sc.width : sc.height) = static_cast<int>(tmp);
    return true;
  }
  if (key == "fps") {  // 0 = simulated time steps 1/30 s; below 1 frame/s people cross the image between frames
    if (!real(sc.fps, 0, 240)) return false;
    if (sc.fps > 0 && sc.fps < 1) {
      why = key + ": expected 0 or a number in [1, 240]";
      return false;
    }
    return true;
  }
  if (key == "focal_px") return real(sc.focal_px, 0, 100000);
  if (key == "cx") return real(sc.cx, -10000, 10000);
  if (key == "cy") return real(sc.cy, -10000, 10000);
  if (key == "baseline_mm") return real(sc.baseline_mm, 1, 10000);
  if (key == "frames") {
    if (!real(tmp, 0, 1e9)) return false;
    sc.frames = static_cast<std::uint32_t>(tmp);
    return true;
  }
  if (key == "seed") {
    if (!real(tmp, 0, 4294967295.0)) return false;
    sc.seed = static_cast<std::uint64_t>(tmp);
    return true;
  }
  if (key == "mount_height_mm") return real(sc.mount_height_mm, 4500, 20000);
  if (key == "tilt_deg") return real(sc.tilt_deg, 10, 80);
  if (key == "arrival_per_min") return real(sc.arrival_per_min, 0, 2000);
  if (key == "initial_people") {
    if (!real(tmp, 0, 64)) return false;
    sc.initial_people = static_cast<int>(tmp);
    return true;
  }
  if (key == "route_weights") {
    if (!nums(val, vs, 4) || vs[0] < 0 || vs[1] < 0 || vs[2] < 0 || vs[3] < 0 || vs[0] + vs[1] + vs[2] + vs[3] <= 0) {
      why = key + ": expected four weights >= 0 (ground_long, ground_cross, gallery, ramp), not all 0";
      return false;
    }
    for (int i = 0; i < 4; ++i) sc.route_weights[i] = vs[static_cast<std::size_t>(i)];
    return true;
  }
  if (key == "group_prob") return real(sc.group_prob, 0, 1);
  if (key == "dwell_prob") return real(sc.dwell_prob, 0, 1);
  if (key == "dwell_s") return range(sc.dwell_min_s, sc.dwell_max_s, 0, 3600);
  if (key == "uturn_prob") return real(sc.uturn_prob, 0, 1);
  if (key == "personal_space_mm") return real(sc.personal_space_mm, 0, 2000);
  if (key == "speed_mps") return range(sc.speed_min_mps, sc.speed_max_mps, 0.1, 5);
  if (key == "height_mm") return range(sc.height_min_mm, sc.height_max_mm, 800, 2200);
  if (key == "sun_elevation_deg") return real(sc.sun_elevation_deg, 15, 90);
  if (key == "sun_azimuth_deg") return real(sc.sun_azimuth_deg, -360, 360);
  if (key == "sun_strength") return real(sc.sun_strength, 0, 4);
  if (key == "ambient") return real(sc.ambient, 0.02, 4);
  if (key == "shadow_strength") return real(sc.shadow_strength, 0, 1);
  if (key == "shadow_softness_mm") return real(sc.shadow_softness_mm, 1, 1000);
  if (key == "drift") return real(sc.drift, 0, 0.5);
  if (key == "drift_period_s") return real(sc.drift_period_s, 1, 100000);
  if (key == "noise") return real(sc.noise, 0, 40);
  if (key == "gain_steps") {
    sc.gain_steps.clear();
    if (val.empty()) return true;
    std::istringstream in(val);
    std::string item;
    while (std::getline(in, item, ',')) {
      item = trim(item);
      const std::size_t colon = item.find(':');
      double f = 0, g = 0;
      if (colon == std::string::npos || !num(trim(item.substr(0, colon)), f) || !num(trim(item.substr(colon + 1)), g) ||
          f < 0 || f > 4294967295.0 || g < 0.1 || g > 4) {
        why = key + ": expected FRAME:GAIN,FRAME:GAIN,... with FRAME in [0, 4294967295] and gain in [0.1, 4]";
        return false;
      }
      sc.gain_steps.push_back(GainStep{static_cast<std::uint32_t>(f), g});
    }
    return true;
  }
  if (key == "bayer") {
    if (!val.empty() && val != "RGGB" && val != "BGGR" && val != "GRBG" && val != "GBRG") {
      why = "bayer: expected RGGB, BGGR, GRBG, GBRG or empty";
      return false;
    }
    sc.bayer = val;
    return true;
  }
  // line.NAME.field / zone.NAME.field
  const std::size_t d1 = key.find('.');
  const std::size_t d2 = d1 == std::string::npos ? d1 : key.find('.', d1 + 1);
  if (d2 != std::string::npos) {
    const std::string kind = key.substr(0, d1), name = key.substr(d1 + 1, d2 - d1 - 1), field = key.substr(d2 + 1);
    if ((kind == "line" || kind == "zone") && !valid_name(name)) {
      why = key + ": instance names are 1-23 characters of [A-Za-z0-9_-]";
      return false;
    }
    if (kind == "line") {
      ScenarioLine& l = line_named(sc, name);
      if (field == "from" || field == "to") {
        if (!nums(val, vs, 2)) {
          why = key + ": expected X,Y on the floor, mm";
          return false;
        }
        (field == "from" ? l.from : l.to) = FloorPoint{vs[0], vs[1]};
        return true;
      }
      if (field == "in") {
        if (val != "left" && val != "right") {
          why = key + ": expected left or right (of from->to, seen from above)";
          return false;
        }
        l.in_left = val == "left";
        return true;
      }
      if (field == "hysteresis_mm" || field == "min_height_mm") {
        if (!real(tmp, 0, 5000)) return false;
        (field == "hysteresis_mm" ? l.hysteresis_mm : l.min_height_mm) = static_cast<int>(tmp);
        return true;
      }
    }
    if (kind == "zone" && field == "rect") {
      if (!nums(val, vs, 4) || vs[0] >= vs[2] || vs[1] >= vs[3]) {
        why = key + ": expected X0,Y0,X1,Y1 on the floor with X0 < X1, Y0 < Y1, mm";
        return false;
      }
      ScenarioZone& z = zone_named(sc, name);
      z.x0_mm = vs[0];
      z.y0_mm = vs[1];
      z.x1_mm = vs[2];
      z.y1_mm = vs[3];
      return true;
    }
  }
  why = "unknown key '" + key + "' (docs/sim.md lists the scenario keys)";
  return false;
}

}  // namespace

bool parse_scenario(const std::string& text, const std::string& origin, Scenario& out, std::string& err) {
  out = Scenario{};
  if (!for_each_ini_line(text, origin, err, [&](const std::string& key, const std::string& val, std::string& why) {
        return apply(out, key, val, why);
      }))
    return false;
  for (const auto& l : out.lines)
    if (l.from.x_mm == l.to.x_mm && l.from.y_mm == l.to.y_mm) {
      err = origin + ": line." + l.name + ": needs distinct from and to points";
      return false;
    }
  if (out.lines.size() > 8 || out.zones.size() > 8) {
    err = origin + ": at most 8 lines and 8 zones";
    return false;
  }
  return true;
}

bool override_scenario(const std::string& text, const std::string& origin, Scenario& sc, std::string& err) {
  Scenario out = sc;
  if (!for_each_ini_line(text, origin, err, [&](const std::string& key, const std::string& val, std::string& why) {
        return apply(out, key, val, why);
      }))
    return false;
  sc = out;
  return true;
}

bool load_scenario(const std::string& path, Scenario& out, std::string& err) {
  std::ifstream in(path);
  if (!in) {
    err = path + ": cannot open scenario";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path, out, err);
}

const char* builtin_scenario_text() {
  return "# built-in: the endless atrium camera.driver = sim shows when sim.scenario is empty\n"
         "name = builtin-endless\n"
         "frames = 0\n"
         "seed = 7\n"
         "arrival_per_min = 24\n"
         "initial_people = 6\n"
         "route_weights = 1,0.7,1,0.4\n"
         "group_prob = 0.2\n"
         "dwell_prob = 0.1\n"
         "uturn_prob = 0.05\n"
         "line.ground.from = -1000,8000\n"
         "line.ground.to = 5000,8000\n"
         "line.ground.in = left\n"
         "line.gallery.from = -4600,10000\n"
         "line.gallery.to = -1700,10000\n"
         "line.gallery.in = right\n"
         "zone.ground_near.rect = -1400,6000,5900,12000\n"
         "zone.gallery_all.rect = -4800,8000,-1600,15000\n";
}

}  // namespace hc::drivers::sim
