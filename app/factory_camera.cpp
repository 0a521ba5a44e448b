// app/factory_camera.cpp — constructs the real-camera drivers (libdc1394, V4L2) and the camera wrappers.
#include "factory_camera.hpp"

#include <cstdlib>

#include "dc1394/dc1394_camera.hpp"
#include "drivers_factory.hpp"
#include "faulty/faulty_camera.hpp"
#include "rectify/rectify_camera.hpp"
#include "v4l2/v4l2_camera.hpp"

namespace hc::app {

std::unique_ptr<hal::StereoCamera> wrap_camera(std::unique_ptr<hal::StereoCamera> cam, const Config& cfg,
                                               hal::Clock& clock, std::string& err) {
  if (!cam) return nullptr;
  const std::string& distort = cfg.get_str("camera.distort_calib");
  if (!distort.empty()) {
    drivers::StereoCalibration c;
    if (!drivers::read_calibration(distort, c, err)) {
      err = "camera.distort_calib: " + err;
      return nullptr;
    }
    cam = std::make_unique<drivers::DistortingCamera>(std::move(cam), c);
  }
  const std::string& faults = cfg.get_str("camera.faults");
  if (!faults.empty()) {
    drivers::FaultSchedule s;
    s.repeat = cfg.get_bool("camera.faults_repeat");
    std::string_view bad;
    if (!drivers::parse_fault_schedule(faults, s, bad)) {
      err = "camera.faults: cannot use '" + std::string(bad) + "' (KIND:AFTER_FRAMES:LENGTH, KIND = unplug|stall|garbage, at most " +
            std::to_string(drivers::FaultSchedule::kMaxEvents) + " events)";
      return nullptr;
    }
    cam = std::make_unique<drivers::FaultyCamera>(std::move(cam), clock, s);
  }
  const std::string& calib = cfg.get_str("camera.calibration");
  if (!calib.empty()) {
    drivers::StereoCalibration c;
    if (!drivers::read_calibration(calib, c, err)) {
      err = "camera.calibration: " + err;
      return nullptr;
    }
    hal::CameraInfo raw;
    if (cam->info(raw) == hal::Status::ok && (c.width || c.height) && (c.width != raw.width || c.height != raw.height)) {
      err = "camera.calibration: made at " + std::to_string(c.width) + "x" + std::to_string(c.height) +
            " but the camera delivers " + std::to_string(raw.width) + "x" + std::to_string(raw.height);
      return nullptr;
    }
    if (!(c.width || c.height)) {
      c.width = raw.width;
      c.height = raw.height;
    }
    drivers::Rectification r;
    if (!drivers::compute_rectification(c, r, err)) {
      err = "camera.calibration: " + err;
      return nullptr;
    }
    cam = std::make_unique<drivers::RectifyingCamera>(std::move(cam), c);
  }
  return cam;
}

std::unique_ptr<hal::StereoCamera> make_dc1394_camera(const Config& cfg, hal::Clock& clock, std::string& err) {
  drivers::Dc1394Options o;
  o.info = camera_info_from_config(cfg);
  const std::string& guid = cfg.get_str("dc1394.guid");
  if (!guid.empty()) {
    char* end = nullptr;
    o.guid = std::strtoull(guid.c_str(), &end, 16);
    if (!end || *end != '\0' || o.guid == 0) {
      err = "dc1394.guid '" + guid + "' is not a hexadecimal GUID";
      return nullptr;
    }
  }
  const std::string& bayer = cfg.get_str("dc1394.bayer");
  o.bayer_auto = bayer == "auto";
  if (!o.bayer_auto && !drivers::decode::parse_bayer(bayer, o.bayer)) {
    err = "dc1394.bayer '" + bayer + "' is not a pattern";
    return nullptr;
  }
  o.format7_mode = static_cast<int>(cfg.get_int("dc1394.format7_mode"));
  o.mono16 = cfg.get_str("dc1394.coding") == "mono16";
  o.dma_buffers = static_cast<int>(cfg.get_int("dc1394.dma_buffers"));
  o.iso_speed_mbps = cfg.get_str("dc1394.iso_speed") == "800" ? 800 : 400;
  return wrap_camera(std::make_unique<drivers::Dc1394Camera>(o), cfg, clock, err);
}

std::unique_ptr<hal::StereoCamera> make_v4l2_camera(const Config& cfg, hal::Clock& clock, std::string& err) {
  drivers::V4l2Options o;
  o.info = camera_info_from_config(cfg);
  o.device = cfg.get_str("v4l2.device");
  o.format = cfg.get_str("v4l2.format") == "grey" ? drivers::V4l2Format::grey : drivers::V4l2Format::yuyv;
  o.buffers = static_cast<int>(cfg.get_int("v4l2.buffers"));
  o.swap_views = cfg.get_bool("v4l2.swap_views");
  if (o.info.width % 2 != 0) {
    err = "camera.width must be even for v4l2 (YUYV pairs)";
    return nullptr;
  }
  return wrap_camera(std::make_unique<drivers::V4l2Camera>(o), cfg, clock, err);
}

}  // namespace hc::app
