// app/factory_camera.cpp — constructs the real-camera drivers: libdc1394 and V4L2 (camera-drivers issue).
#include "drivers_factory.hpp"

namespace hc::app {

std::unique_ptr<hal::StereoCamera> make_dc1394_camera(const Config&, hal::Clock&, std::string& err) {
  err = "camera.driver 'dc1394' is not part of this build yet";
  return nullptr;
}

std::unique_ptr<hal::StereoCamera> make_v4l2_camera(const Config&, hal::Clock&, std::string& err) {
  err = "camera.driver 'v4l2' is not part of this build yet";
  return nullptr;
}

}  // namespace hc::app
