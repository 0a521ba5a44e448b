// app/config/keys_vision.cpp — configuration keys for background, shadow, stereo.
#include "config/keys.hpp"

namespace hc::app {

std::span<const KeyDesc> vision_keys() { return {}; }

}  // namespace hc::app

#include "pipeline_config.hpp"

namespace hc::app {
bool apply_vision_keys(const Config&, fw::PipelineConfig&, std::string&) { return true; }
}  // namespace hc::app
