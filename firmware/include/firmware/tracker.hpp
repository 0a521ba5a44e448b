// firmware/tracker.hpp — fixed-point EKF multi-person tracker (Sec. 4 of Terabayashi et al.).
#pragma once
#include <cstdint>

namespace hc::fw {

struct TrackParams {
  int birth_hits = 3;            // consistent hits before a track is confirmed
  int death_misses = 10;         // misses before a track is dropped
  int gate_sigma_q8 = 3 * 256;   // Mahalanobis gate
};

}  // namespace hc::fw
