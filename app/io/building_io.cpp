// app/io/building_io.cpp — building interfaces (foundation: none wired yet; the building-interfaces issue fills this).
#include "io/building_io.hpp"

namespace hc::app {

struct BuildingIo::Impl {};

BuildingIo::BuildingIo() = default;
BuildingIo::~BuildingIo() { shutdown(); }

bool BuildingIo::init(const Config&, Appliance&, std::string&) { return true; }
void BuildingIo::after_frame(const Snapshot&, const fw::PipelineOutput&) {}
void BuildingIo::shutdown() {
  delete impl_;
  impl_ = nullptr;
}

}  // namespace hc::app
