// firmware/region_colour.hpp — a person candidate's mean colour, an identity cue for the tracker's assignment.
#pragma once
#include <cstdint>

#include "firmware/image.hpp"
#include "firmware/labeling.hpp"

namespace hc::fw {

// Why: in a crowd two people near each other are both inside each other's kinematic gate, and the
// optimal assignment by position alone can swap them (an ID switch at a count line counts twice).
// Clothes differ: the mean colour of the region's pixels (those of its box whose disparity is within
// tolerance_q4 of the measurement's) is kept per track and added to the assignment cost.
// Sets m.rgb and m.has_colour (false when no pixel qualifies). No allocation.
void region_colour(ImageView<const std::uint8_t> image, ImageView<const std::uint16_t> disparity_q4, Measurement& m,
                   int tolerance_q4 = 16);

}  // namespace hc::fw
