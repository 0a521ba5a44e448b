// app/config/keys_camera.cpp — configuration keys for dc1394, v4l2, rectification, fault recovery.
#include "config/keys.hpp"

namespace hc::app {

std::span<const KeyDesc> camera_keys() { return {}; }

}  // namespace hc::app
