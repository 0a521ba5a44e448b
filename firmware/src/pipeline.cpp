// firmware/pipeline.cpp — wires the vision stages for one frame (foundation: frame counting only;
// the vision issue fills in background, shadow, stereo, labeling, tracking and counting).
#include "firmware/pipeline.hpp"

namespace hc::fw {

class PipelineImpl {
 public:
  PipelineConfig cfg;
  std::uint32_t frame = 0;
};

Pipeline::Pipeline() = default;
Pipeline::~Pipeline() = default;

PipelineStatus Pipeline::init(const PipelineConfig& cfg) {
  if (cfg.width <= 0 || cfg.height <= 0 || cfg.focal_px <= 0 || cfg.baseline_mm <= 0) return PipelineStatus::bad_geometry;
  if (cfg.width > hc::cap::kMaxWidth || cfg.height > hc::cap::kMaxHeight) return PipelineStatus::too_large;
  if (cfg.max_disparity <= 0 || cfg.max_disparity > hc::cap::kMaxDisparity) return PipelineStatus::bad_parameter;
  impl_ = std::make_unique<PipelineImpl>();
  impl_->cfg = cfg;
  return PipelineStatus::ok;
}

void Pipeline::step(const FrameIn& in, PipelineOutput& out, std::uint64_t (*now_us)()) {
  (void)in;
  (void)now_us;
  out = PipelineOutput{};
  out.frame = ++impl_->frame;
  out.n_zones = impl_->cfg.n_zones;
}

void Pipeline::relearn_background() {}
void Pipeline::reset_tracks() {}
const PipelineConfig& Pipeline::config() const { return impl_->cfg; }

}  // namespace hc::fw
