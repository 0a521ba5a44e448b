// app/pipeline_config.cpp — turns configuration keys and camera geometry into the firmware's PipelineConfig.
#include "pipeline_config.hpp"

namespace hc::app {

bool make_pipeline_config(const Config& cfg, const hal::CameraInfo& cam, fw::PipelineConfig& out, std::string& err) {
  out = fw::PipelineConfig{};
  out.width = cam.width;
  out.height = cam.height;
  out.channels = static_cast<int>(hal::bytes_per_pixel(cam.format));
  out.focal_px = cam.focal_px;
  out.cx_px = cam.cx_px;
  out.cy_px = cam.cy_px;
  out.baseline_mm = cam.baseline_mm;
  out.fps = cam.fps > 0 ? cam.fps : cfg.get_real("camera.fps");
  out.max_disparity = static_cast<int>(cfg.get_int("run.max_disparity"));
  if (out.max_disparity > hc::cap::kMaxDisparity) {
    err = "run.max_disparity " + std::to_string(out.max_disparity) + " exceeds this board's compiled capacity " +
          std::to_string(hc::cap::kMaxDisparity);
    return false;
  }
  return apply_vision_keys(cfg, out, err) && apply_tracking_keys(cfg, out, err);
}

}  // namespace hc::app
