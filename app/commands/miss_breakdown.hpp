// app/commands/miss_breakdown.hpp — why each MOTA miss and false positive of `headcount eval` happened.
#pragma once
#include <cstdint>
#include <vector>

#include "commands/mot_match.hpp"

namespace hc::app {

// Every missed person-frame falls in exactly one class, tested in this order:
//   hidden           under hidden_share of the person's box shows them (truth/ids; unknown: never)
//   no_detection     no candidate (a person-sized measurement) within 2 match_mm: not segmented, or
//                    merged with a neighbour's region; no_detection_far when the person's disparity
//                    is under 2 px (z > b f / 2)
//   candidate_off    the nearest candidate is match_mm..2 match_mm away: measured off (depth at long
//                    range, a region cut by the border or holding part of a neighbour); _far likewise
//   neighbours_track a candidate within match_mm, and the confirmed track within 2 match_mm is
//                    matched to someone else: the person is merged into a companion's track
//   track_off        a candidate within match_mm and an unmatched track within 2 match_mm: the
//                    person's own track is off by match_mm..2 match_mm (it is also a false positive)
//   no_track         a candidate within match_mm but no track within 2 match_mm: not yet confirmed,
//                    or lost
// Every false positive (an unmatched track that is scored) falls in one class:
//   fp_offset        within 2 match_mm of a cared-for person who has no track matched (track_off)
//   fp_duplicate     within 2 match_mm of a person matched to another track
//   fp_ghost         farther than 2 match_mm from every person
struct MissBreakdown {
  long hidden = 0, no_detection = 0, no_detection_far = 0, candidate_off = 0, candidate_off_far = 0;
  long neighbours_track = 0, track_off = 0, no_track = 0;
  long fp_offset = 0, fp_duplicate = 0, fp_ghost = 0;
};

struct BreakdownInputs {
  const MotPoint* truth = nullptr;  // n people of the frame
  const bool* care = nullptr;       // scored people
  const int* row_to_hyp = nullptr;  // the frame's MOT matching (-1 = none)
  const double* visible_share = nullptr;  // per person, share of its box that shows it; < 0 unknown
  int n = 0;
  const MotPoint* hyp = nullptr;    // m confirmed tracks
  const unsigned char* hyp_scored = nullptr;  // non-zero: unmatched, it counts as a false positive
  int m = 0;
  const std::vector<MotPoint>* candidates = nullptr;  // the frame's measurements
  double match_mm = 500;
  double far_z_mm = 0;              // z beyond which a person's disparity is under 2 px (0: none is far)
  double hidden_share = 0.15;
};

void add_frame_breakdown(const BreakdownInputs& in, MissBreakdown& out);

}  // namespace hc::app
