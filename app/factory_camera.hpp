// app/factory_camera.hpp — the camera wrappers a configuration asks for (distortion, faults, rectification).
#pragma once
#include <memory>
#include <string>

#include "config/config.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"

namespace hc::app {

// Wraps `inner` as the camera.* keys say, innermost first: camera.distort_calib (raw lens
// images from a rectified source), camera.faults (injected unplug/stall/garbage), and
// camera.calibration (rectification; the geometry then comes from the calibration). With none
// of them set, returns `inner` unchanged. nullptr with err on a bad file or schedule.
// make_dc1394_camera/make_v4l2_camera already apply it; make_camera should apply it to the
// other drivers (pattern, sim, replay).
std::unique_ptr<hal::StereoCamera> wrap_camera(std::unique_ptr<hal::StereoCamera> inner, const Config& cfg,
                                               hal::Clock& clock, std::string& err);

}  // namespace hc::app
