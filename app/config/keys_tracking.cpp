// app/config/keys_tracking.cpp — configuration keys for labeling, tracking, count lines, zones.
#include "config/keys.hpp"

namespace hc::app {

std::span<const KeyDesc> tracking_keys() { return {}; }

}  // namespace hc::app

#include "pipeline_config.hpp"

namespace hc::app {
bool apply_tracking_keys(const Config&, fw::PipelineConfig&, std::string&) { return true; }
}  // namespace hc::app
