// app/config/keys_sim.cpp — configuration keys for the simulated atrium camera and the replay driver.
#include "config/keys.hpp"

namespace hc::app {

static const KeyDesc kSimKeys[] = {
    {"sim.scenario", KeyType::string, "", 0, 0, "255",
     "scenario INI for camera.driver = sim; empty = the built-in endless atrium; a relative path is tried "
     "against the working directory, then against board/<board.name>/ under it"},
    {"sim.seed", KeyType::integer, "0", 0, 4294967295.0, nullptr,
     "random seed for the simulated scene; 0 = the scenario's own seed"},
    {"sim.loop", KeyType::boolean, "true", 0, 0, nullptr,
     "restart a finite scenario at frame 0 when it ends (false: end of stream)"},
    {"replay.dir", KeyType::string, "", 0, 0, "255",
     "replay directory for camera.driver = replay (calib.ini, left/, right/; docs/replay-format.md)"},
    {"replay.realtime", KeyType::boolean, "true", 0, 0, nullptr,
     "pace replayed frames at calib.ini's fps (false: as fast as the pipeline takes them)"},
    {"replay.loop", KeyType::boolean, "false", 0, 0, nullptr,
     "start the replay again at frame 0 after the last frame (false: end of stream)"},
};

std::span<const KeyDesc> sim_keys() { return kSimKeys; }

}  // namespace hc::app
