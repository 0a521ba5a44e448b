// app/config/schema.cpp — concatenates every module's key table into the one schema.
#include <vector>

#include "config/config.hpp"
#include "config/keys.hpp"

namespace hc::app {

std::span<const KeyDesc> full_schema() {
  static const std::vector<KeyDesc> all = [] {
    std::vector<KeyDesc> v;
    for (auto part : {core_keys(), camera_keys(), sim_keys(), vision_keys(), tracking_keys(), io_keys()}) {
      v.insert(v.end(), part.begin(), part.end());
    }
    return v;
  }();
  return all;
}

}  // namespace hc::app
