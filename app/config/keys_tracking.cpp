// app/config/keys_tracking.cpp — configuration keys for labeling, tracking, count lines and zones.
#include "config/keys.hpp"
#include "pipeline_config.hpp"

namespace hc::app {

// Count lines and zones (contract: the simulator's site.conf writes these; see firmware/counting.hpp).
static const KeyDesc kTrackingKeys[] = {
    {"line.*.p0_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr,
     "count line start point x,y,z in the camera frame, mm"},
    {"line.*.p1_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr, "count line end point x,y,z, mm"},
    {"line.*.in_side_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr,
     "a point on the floor on the line's 'in' side, mm (with p0, p1 it fixes the floor plane)"},
    {"line.*.hysteresis_mm", KeyType::integer, "300", 0, 5000, nullptr,
     "distance past the line before a crossing counts, mm"},
    {"line.*.min_height_mm", KeyType::integer, "0", 0, 3000, nullptr,
     "people shorter than this are not counted on this line; 0 = everyone"},
    {"zone.*.min_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr, "zone box minimum corner x,y,z, camera frame, mm"},
    {"zone.*.max_mm", KeyType::vec3, nullptr, -1e6, 1e6, nullptr, "zone box maximum corner x,y,z, mm"},
};

std::span<const KeyDesc> tracking_keys() { return kTrackingKeys; }

bool apply_tracking_keys(const Config&, fw::PipelineConfig&, std::string&) { return true; }

}  // namespace hc::app
