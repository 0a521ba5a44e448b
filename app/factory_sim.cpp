// app/factory_sim.cpp — constructs the simulated-atrium and replay cameras from the configuration.
#include <sys/stat.h>

#include "drivers_factory.hpp"
#include "replay/replay_camera.hpp"
#include "sim/sim_camera.hpp"

namespace hc::app {

namespace {
bool is_file(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
}  // namespace

std::string resolve_scenario_path(const Config& cfg, const std::string& path) {
  if (path.empty() || path[0] == '/' || is_file(path)) return path;
  const std::string in_board = "board/" + cfg.get_str("board.name") + "/" + path;
  return is_file(in_board) ? in_board : path;
}

bool load_sim_scenario(const Config& cfg, drivers::sim::Scenario& sc, std::string& err) {
  const std::string& name = cfg.get_str("sim.scenario");
  if (name.empty()) return drivers::sim::parse_scenario(drivers::sim::builtin_scenario_text(), "built-in scenario", sc, err);
  return drivers::sim::load_scenario(resolve_scenario_path(cfg, name), sc, err);
}

std::unique_ptr<hal::StereoCamera> make_sim_camera(const Config& cfg, hal::Clock& clock, std::string& err) {
  drivers::sim::Scenario sc;
  if (!load_sim_scenario(cfg, sc, err)) {
    err = "camera.driver 'sim': " + err;
    return nullptr;
  }
  // The camera.* keys decide the image geometry (the board's buffers are sized on them); the
  // scenario decides the scene.
  return std::make_unique<drivers::sim::SimCamera>(std::move(sc), camera_info_from_config(cfg),
                                                   static_cast<std::uint64_t>(cfg.get_int("sim.seed")),
                                                   cfg.get_bool("sim.loop"), clock);
}

std::unique_ptr<hal::StereoCamera> make_replay_camera(const Config& cfg, hal::Clock& clock, std::string& err) {
  const std::string& dir = cfg.get_str("replay.dir");
  if (dir.empty()) {
    err = "camera.driver 'replay' needs replay.dir (a directory written by `headcount sim` or `record`)";
    return nullptr;
  }
  const hal::PixelFormat fmt =
      cfg.get_str("camera.format") == "gray8" ? hal::PixelFormat::gray8 : hal::PixelFormat::rgb8;
  return std::make_unique<drivers::ReplayCamera>(dir, cfg.get_bool("replay.realtime"), cfg.get_bool("replay.loop"),
                                                 fmt, clock);
}

}  // namespace hc::app
