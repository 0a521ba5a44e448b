// app/commands/miss_breakdown.cpp — classification of one frame's misses and false positives (miss_breakdown.hpp).
#include "commands/miss_breakdown.hpp"

#include <algorithm>
#include <cmath>

namespace hc::app {
namespace {
double dist(const MotPoint& a, const MotPoint& b) { return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm, a.z_mm - b.z_mm); }
}  // namespace

void add_frame_breakdown(const BreakdownInputs& in, MissBreakdown& out) {
  const double reach = 2 * in.match_mm;
  std::vector<int> hyp_row(static_cast<std::size_t>(in.m), -1);  // the person each track is matched to
  for (int i = 0; i < in.n; ++i)
    if (in.row_to_hyp[i] >= 0 && in.row_to_hyp[i] < in.m) hyp_row[static_cast<std::size_t>(in.row_to_hyp[i])] = i;
  for (int i = 0; i < in.n; ++i) {
    if (!in.care[i] || (in.row_to_hyp[i] >= 0 && in.row_to_hyp[i] < in.m)) continue;
    const MotPoint& t = in.truth[i];
    if (in.visible_share && in.visible_share[i] >= 0 && in.visible_share[i] < in.hidden_share) {
      ++out.hidden;
      continue;
    }
    double cand_mm = 1e300;
    for (const MotPoint& c : *in.candidates) cand_mm = std::min(cand_mm, dist(c, t));
    const bool far = in.far_z_mm > 0 && t.z_mm > in.far_z_mm;
    if (cand_mm > reach) {
      ++(far ? out.no_detection_far : out.no_detection);
      continue;
    }
    if (cand_mm > in.match_mm) {
      ++(far ? out.candidate_off_far : out.candidate_off);
      continue;
    }
    int nearest = -1;
    double best = reach;
    for (int j = 0; j < in.m; ++j)
      if (const double d = dist(in.hyp[j], t); d <= best) {
        best = d;
        nearest = j;
      }
    if (nearest < 0)
      ++out.no_track;
    else if (hyp_row[static_cast<std::size_t>(nearest)] >= 0)
      ++out.neighbours_track;
    else
      ++out.track_off;
  }
  for (int j = 0; j < in.m; ++j) {
    if (!in.hyp_scored[j] || hyp_row[static_cast<std::size_t>(j)] >= 0) continue;
    int nearest = -1;
    double best = reach;
    for (int i = 0; i < in.n; ++i)
      if (const double d = dist(in.hyp[j], in.truth[i]); d <= best) {
        best = d;
        nearest = i;
      }
    if (nearest < 0)
      ++out.fp_ghost;
    else if (in.row_to_hyp[nearest] >= 0 && in.row_to_hyp[nearest] < in.m)
      ++out.fp_duplicate;
    else if (in.care[nearest])
      ++out.fp_offset;
    else
      ++out.fp_ghost;  // nearest to a don't-care person only: as good as near nobody scored
  }
}

}  // namespace hc::app
