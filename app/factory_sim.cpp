// app/factory_sim.cpp — constructs the simulated-atrium and replay cameras (simulator issue).
#include "drivers_factory.hpp"

namespace hc::app {

std::unique_ptr<hal::StereoCamera> make_sim_camera(const Config&, hal::Clock&, std::string& err) {
  err = "camera.driver 'sim': the atrium simulator is not part of this build yet";
  return nullptr;
}

std::unique_ptr<hal::StereoCamera> make_replay_camera(const Config&, hal::Clock&, std::string& err) {
  err = "camera.driver 'replay': the replay driver is not part of this build yet";
  return nullptr;
}

}  // namespace hc::app
