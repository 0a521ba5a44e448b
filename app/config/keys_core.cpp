// app/config/keys_core.cpp — keys for the board, camera selection and geometry, the run loop, the watchdog.
#include "config/keys.hpp"

namespace hc::app {

static const KeyDesc kCoreKeys[] = {
    {"board.name", KeyType::string, "unnamed", 0, 0, "31", "board name shown in status and version"},
    {"board.site_conf", KeyType::string, "", 0, 0, "255",
     "site file (count lines, zones) loaded after board.conf when no --config is given; relative to the board folder"},
    {"camera.driver", KeyType::choice, "pattern", 0, 0, "pattern|sim|replay|dc1394|v4l2|null",
     "camera backend: pattern = moving test pattern, sim = simulated atrium, replay = recorded directory"},
    {"camera.width", KeyType::integer, "640", 16, 4096, nullptr, "image width, pixels (pattern/sim/null cameras)"},
    {"camera.height", KeyType::integer, "480", 16, 4096, nullptr, "image height, pixels"},
    {"camera.fps", KeyType::real, "30", 0.001, 240, "0",
     "frame rate the camera is paced at; 0 = as fast as possible (pattern/sim: a frame period of at least "
     "camera.timeout_ms is an error)"},
    {"camera.focal_px", KeyType::real, "513.5", 1, 100000, nullptr,
     "focal length in pixels, f/p (Bumblebee2: 3.8 mm / 7.4 um = 513.5 at 640x480)"},
    {"camera.cx", KeyType::real, "319.5", -10000, 10000, nullptr, "principal point u0, pixels"},
    {"camera.cy", KeyType::real, "239.5", -10000, 10000, nullptr, "principal point v0, pixels"},
    {"camera.baseline_mm", KeyType::real, "120", 1, 10000, nullptr, "stereo baseline b, millimetres"},
    {"camera.timeout_ms", KeyType::integer, "1000", 10, 60000, nullptr,
     "no frame for this long = camera fault (stalled or unplugged)"},
    {"camera.format", KeyType::choice, "rgb8", 0, 0, "rgb8|gray8", "pixel format the pipeline is fed"},
    {"run.frames", KeyType::integer, "0", 0, 4294967295.0, nullptr, "stop after this many frames; 0 = run until signalled"},
    {"run.max_disparity", KeyType::integer, "64", 1, 256, nullptr,
     "disparity search range, pixels; at most the board's compiled capacity"},
    {"status.interval_ms", KeyType::integer, "1000", 0, 3600000, nullptr,
     "how often the one-line status is printed; 0 = every frame"},
    {"status.enabled", KeyType::boolean, "true", 0, 0, nullptr, "print the one-line live status on stderr"},
    {"watchdog.driver", KeyType::choice, "none", 0, 0, "none|systemd|dev", "watchdog kicked by the main loop"},
    {"watchdog.device", KeyType::string, "/dev/watchdog", 0, 0, "127", "watchdog device when watchdog.driver = dev"},
    {"watchdog.timeout_ms", KeyType::integer, "5000", 100, 600000, nullptr, "watchdog timeout"},
};

std::span<const KeyDesc> core_keys() { return kCoreKeys; }

}  // namespace hc::app
