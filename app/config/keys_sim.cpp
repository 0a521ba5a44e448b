// app/config/keys_sim.cpp — configuration keys for simulated camera, replay driver.
#include "config/keys.hpp"

namespace hc::app {

std::span<const KeyDesc> sim_keys() { return {}; }

}  // namespace hc::app
