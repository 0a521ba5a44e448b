// app/pipeline_config.hpp — turns configuration keys and camera geometry into the firmware's PipelineConfig.
#pragma once
#include <string>

#include "config/config.hpp"
#include "firmware/disparity_fill.hpp"
#include "firmware/pipeline.hpp"
#include "hal/camera.hpp"

namespace hc::app {

// false with err set when the configuration cannot be expressed (too many lines, names too long).
bool make_pipeline_config(const Config& cfg, const hal::CameraInfo& cam, fw::PipelineConfig& out, std::string& err);

// Each stage module maps its own keys (keys_vision.cpp, keys_tracking.cpp).
bool apply_vision_keys(const Config& cfg, fw::PipelineConfig& out, std::string& err);
bool apply_tracking_keys(const Config& cfg, fw::PipelineConfig& out, std::string& err);
// vision.fullframe.*: the full-frame fill post-pass (`headcount disparity` without masks); the
// per-frame pipeline does not use it. false = off (vision.fullframe.fill = false).
bool fullframe_fill_keys(const Config& cfg, fw::DisparityFillParams& out);

}  // namespace hc::app
