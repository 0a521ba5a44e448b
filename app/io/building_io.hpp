// app/io/building_io.hpp — everything the building sees: Modbus, GPIO pulses and relay, console, persisted totals.
#pragma once
#include <string>

#include "config/config.hpp"
#include "firmware/pipeline.hpp"
#include "state.hpp"

namespace hc::app {

class Appliance;

// Lifecycle: init() once after the pipeline (may allocate, starts threads), after_frame() on the
// vision thread after every frame (must not allocate or block), shutdown() once.
class BuildingIo {
 public:
  BuildingIo();
  ~BuildingIo();
  BuildingIo(const BuildingIo&) = delete;
  BuildingIo& operator=(const BuildingIo&) = delete;
  [[nodiscard]] bool init(const Config& cfg, Appliance& appliance, std::string& err);
  void after_frame(const Snapshot& snap, const fw::PipelineOutput& out);
  void shutdown();

 private:
  struct Impl;
  Impl* impl_ = nullptr;
};

}  // namespace hc::app
