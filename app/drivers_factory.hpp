// app/drivers_factory.hpp — builds the HAL backends a configuration selects (the board picks, the app wires).
#pragma once
#include <memory>
#include <string>

#include "config/config.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/watchdog.hpp"

namespace hc::app {

// nullptr with err set when the driver cannot be built from this configuration.
std::unique_ptr<hal::StereoCamera> make_camera(const Config& cfg, hal::Clock& clock, std::string& err);
std::unique_ptr<hal::Watchdog> make_watchdog(const Config& cfg, std::string& err);

// Per-driver constructors, each in the file of the module that owns the driver.
std::unique_ptr<hal::StereoCamera> make_sim_camera(const Config& cfg, hal::Clock& clock, std::string& err);     // factory_sim.cpp
std::unique_ptr<hal::StereoCamera> make_replay_camera(const Config& cfg, hal::Clock& clock, std::string& err);  // factory_sim.cpp
std::unique_ptr<hal::StereoCamera> make_dc1394_camera(const Config& cfg, hal::Clock& clock, std::string& err);  // factory_camera.cpp
std::unique_ptr<hal::StereoCamera> make_v4l2_camera(const Config& cfg, hal::Clock& clock, std::string& err);    // factory_camera.cpp

// The geometry a camera configuration states (camera.width, focal_px, ...).
hal::CameraInfo camera_info_from_config(const Config& cfg);

}  // namespace hc::app
