// app/commands/mot_match.cpp — CLEAR-MOT per-frame matching (kept pairs, then Hungarian) and ID switch count.
#include "commands/mot_match.hpp"

#include <algorithm>
#include <cmath>

namespace hc::app {

MotMatcher::MotMatcher(double match_mm)
    : match_mm_(match_mm),
      assign_(std::make_unique<fw::Assignment<kMaxRows, kMaxCols>>()),
      cost_(static_cast<std::size_t>(kMaxRows) * kMaxCols) {}

bool MotMatcher::match(const MotPoint* truth, const bool* care, int& n, const MotPoint* hyp, int& m, int* row_to_hyp) {
  bool whole = true;
  if (n > kMaxRows || n + m > kMaxCols) {
    whole = false;
    n = std::min(n, kMaxRows);
    m = std::min(m, kMaxCols - n);
  }
  const auto dist = [&](int i, int j) {
    return std::hypot(truth[i].x_mm - hyp[j].x_mm, truth[i].y_mm - hyp[j].y_mm, truth[i].z_mm - hyp[j].z_mm);
  };
  // Step 1: pairs kept from before. kept_row[i] = j, or -1.
  int kept_row[kMaxRows];
  bool hyp_kept[kMaxCols] = {};
  for (int i = 0; i < n; ++i) {
    kept_row[i] = -1;
    const auto it = last_.find(truth[i].id);
    if (it == last_.end()) continue;
    for (int j = 0; j < m; ++j)
      if (hyp[j].id == it->second && !hyp_kept[j] && dist(i, j) <= match_mm_) {
        kept_row[i] = j;
        hyp_kept[j] = true;
        break;
      }
  }
  // Step 2: minimum total distance over the rest; each person has a dummy column (unmatched).
  for (int i = 0; i < n; ++i) {
    std::int64_t* row = cost_.data() + static_cast<std::size_t>(i) * kMaxCols;
    for (int j = 0; j < m; ++j) {
      const double d = dist(i, j);
      const bool allowed = kept_row[i] >= 0 ? j == kept_row[i] : !hyp_kept[j] && d <= match_mm_;
      row[j] = allowed ? static_cast<std::int64_t>(d) : fw::kNoAssignCost;
    }
    for (int k = 0; k < n; ++k)
      row[m + k] = k == i && kept_row[i] < 0 ? static_cast<std::int64_t>(match_mm_) + 1 : fw::kNoAssignCost;
  }
  for (int i = 0; i < n; ++i) row_to_hyp[i] = -1;
  if (n == 0) return whole;
  int r2c[kMaxRows];
  if (!assign_->solve(cost_.data(), n, n + m, r2c)) return false;
  // Step 3: switches.
  for (int i = 0; i < n; ++i) {
    const int j = r2c[i] >= 0 && r2c[i] < m && cost_[static_cast<std::size_t>(i) * kMaxCols + r2c[i]] < fw::kNoAssignCost
                      ? r2c[i]
                      : -1;
    row_to_hyp[i] = j;
    if (j < 0 || !care[i]) continue;
    const auto it = last_.find(truth[i].id);
    if (it != last_.end() && it->second != hyp[j].id) ++idsw_;
    last_[truth[i].id] = hyp[j].id;
  }
  return whole;
}

}  // namespace hc::app
