// firmware/src/guided_split.cpp — cutting a candidate between the predictions of the tracks inside it (guided_split.hpp).
#include "firmware/guided_split.hpp"

#include <algorithm>
#include <cstdlib>

#include "firmware/capacity.hpp"
#include "firmware/split.hpp"

namespace hc::fw {

int split_by_tracks(const StereoGeometry& g, const LabelParams& lp, const GuidedSplitParams& p,
                    ImageView<const std::uint16_t> disparity_q4, const TrackPrediction* pred, int n_pred,
                    Measurement* meas, int n, int capacity, std::uint32_t* cuts) {
  if (!p.enabled || !disparity_q4.valid() || n_pred < 2 || g.baseline_q8 <= 0) return n;
  std::int32_t profile[hc::cap::kMaxWidth];
  const int n_in = n;
  for (int i = 0; i < n_in; ++i) {
    const Measurement m = meas[i];
    if (m.width_mm < p.min_width_mm || m.d_q8 <= 0) continue;
    // The predictions inside the box at the candidate's depth, in column order (insertion sort).
    std::int32_t u_q4[kMaxPieces];
    int k = 0;
    for (int j = 0; j < n_pred; ++j) {
      const TrackPrediction& t = pred[j];
      if (t.u_q4 < m.min_u * 16 || t.u_q4 > m.max_u * 16 + 15 || t.v_q4 < m.min_v * 16 || t.v_q4 > m.max_v * 16 + 15)
        continue;
      if (std::abs(t.d_q8 - m.d_q8) > p.tolerance_q4 * 16) continue;
      if (k == kMaxPieces) break;  // more people than pieces: the first kMaxPieces found cut
      int at = k++;
      while (at > 0 && u_q4[at - 1] > t.u_q4) {
        u_q4[at] = u_q4[at - 1];
        --at;
      }
      u_q4[at] = t.u_q4;
    }
    // Predictions nearer each other than min_separation_mm (px = mm * d / b) stand for one person.
    const std::int64_t sep_q4 = std::int64_t{p.min_separation_mm} * m.d_q8 * 16 / g.baseline_q8;
    int kept = k > 0 ? 1 : 0;
    for (int j = 1; j < k; ++j)
      if (u_q4[j] - u_q4[kept - 1] >= sep_q4) u_q4[kept++] = u_q4[j];
    k = kept;
    if (k < 2 || n + k - 1 > capacity) continue;
    const int bw = m.max_u - m.min_u + 1;
    const std::int32_t mean_q4 = (m.d_q8 + 8) / 16;
    column_profile(disparity_q4, m.min_u, m.max_u, m.min_v, m.max_v, mean_q4, p.tolerance_q4, profile);
    // Cut c (first column of piece c, box-relative): the lowest smoothed column in the middle half
    // of the gap between predictions c-1 and c.
    int cut[kMaxPieces + 1];
    cut[0] = 0;
    cut[k] = bw;
    bool ok = true;
    for (int c = 1; c < k; ++c) {
      const int a = u_q4[c - 1] / 16 - m.min_u, b = u_q4[c] / 16 - m.min_u;
      const int quarter = std::max(1, (b - a) / 4);
      const int lo = std::max({cut[c - 1] + 1, a + quarter, 1}), hi = std::min(b - quarter, bw - 2);
      if (lo > hi) {
        ok = false;
        break;
      }
      cut[c] = lowest_column(profile, lo, hi, lo);
    }
    if (!ok) continue;
    Measurement piece[kMaxPieces];
    for (int c = 0; c < k && ok; ++c) {
      const Region r = piece_stats(disparity_q4, m.min_u + cut[c], m.min_u + cut[c + 1] - 1, m.min_v, m.max_v,
                                   mean_q4 - p.tolerance_q4, mean_q4 + p.tolerance_q4);
      ok = r.n_px >= lp.min_region_px && measure_region(g, lp, r, piece[c]);
    }
    if (!ok) continue;
    meas[i] = piece[0];
    for (int c = 1; c < k; ++c) meas[n++] = piece[c];
    if (cuts) ++*cuts;
  }
  return n;
}

}  // namespace hc::fw
