// app/config/keys.hpp — each module's table of configuration keys (documented in docs/config.md).
#pragma once
#include <span>

#include "config/config.hpp"

namespace hc::app {
std::span<const KeyDesc> core_keys();      // keys_core.cpp: board, camera selection/geometry, run loop, watchdog
std::span<const KeyDesc> camera_keys();    // keys_camera.cpp: dc1394, v4l2, rectification, fault recovery
std::span<const KeyDesc> sim_keys();       // keys_sim.cpp: simulated camera, replay driver
std::span<const KeyDesc> vision_keys();    // keys_vision.cpp: background, shadow, stereo
std::span<const KeyDesc> tracking_keys();  // keys_tracking.cpp: labeling, tracking, count lines, zones
std::span<const KeyDesc> io_keys();        // keys_io.cpp: modbus, gpio, console, storage
}  // namespace hc::app
