// firmware/tracker.hpp — fixed-point EKF multi-person tracker (Sec. 4 of Terabayashi et al.).
#pragma once
#include <cstdint>

#include "firmware/assignment.hpp"
#include "firmware/capacity.hpp"
#include "firmware/counting.hpp"
#include "firmware/ekf.hpp"
#include "firmware/fixed.hpp"
#include "firmware/labeling.hpp"

namespace hc::fw {

struct TrackParams {
  int birth_hits = 3;            // consistent hits before a track is confirmed
  int death_misses = 10;         // misses before a track is dropped
  int gate_sigma_q8 = 3 * 256;   // Mahalanobis gate
  int birth_gate_sigma_q8 = 5 * 256;  // no new track from a measurement this near a live track's prediction
                                      // (its fragments, or two people merged: not a new person)
  bool birth_gate_measured_only = false;  // ... only near a track measured this frame: beside one that found
                                         // nothing (outside its gate) a new track may start, which
                                         // take-over (takeover_mm) then joins to it (a U-turn)
  int gate_mm = 1500;            // and no measurement farther than this from its predicted position, mm (0 = no
                                 // cap): the Mahalanobis gate of a track predicted only for a few frames grows
                                 // wide enough to take the next person along (a track jumping between people
                                 // across a count line counts a crossing nobody made)
  int tentative_misses = 2;      // a tentative track is dropped after this many misses
  int accel_sigma_mm_s2 = 3000;  // process noise: random acceleration of a walking person, mm/s^2
  int meas_sigma_uv_q4 = 48;     // measurement noise of the region centre u, v, 1/16 px (3 px, chosen at 640x480)
  int meas_sigma_d_q4 = 4;       // measurement noise of the mean disparity, 1/16 px
  int init_speed_sigma_mm_s = 1500;  // velocity uncertainty of a new track, mm/s
  int min_z_mm = 300;            // nearest valid distance from the camera
  int reid_frames = 30;          // a confirmed track lost (death_misses) keeps its identity this many frames:
                                 // a new track confirmed where it would be by now takes its id (0 = off)
  int reid_mm = 1200;            // ... within this distance of its last position moved on at its velocity
  int takeover_mm = 0;           // a track confirmed this near a coasting track that has not been measured since
                                 // before the new one was born continues that track (same row and id; 0 = off)
  int colour_sigma = 16;         // grey levels: expected change of a person's mean colour between frames;
                                 // the colour distance in these units is added to the assignment cost (0 = off)
  bool coast_on_floor = true;    // a track predicted only loses the up-down part of its velocity (people walk
                                 // on the floor; a velocity up or down is the region's centre moving as legs or
                                 // heads are hidden, and coasting on it walks the track through count lines)
  std::int32_t up_q12[3] = {0, 0, 0};  // the world's up direction in the camera frame, unit x 4096 (0: unknown, off)
};

// Where a confirmed track is expected in the next frame: its EKF prediction through Eq. (9).
struct TrackPrediction {
  std::int32_t u_q4 = 0, v_q4 = 0;  // 1/16 px
  std::int32_t d_q8 = 0;            // 1/256 px
};

// One row of the track table.
struct Track {
  bool used = false;
  bool confirmed = false;
  std::uint32_t id = 0;          // assigned at confirmation, 1, 2, ...; 0 while tentative
  std::int32_t hits = 0;         // measurement updates so far
  std::int32_t misses = 0;       // consecutive frames without an update
  std::int32_t height_mm = 0;    // smoothed 3D height of the region (image box at its depth)
  Vec3Mm head_mm;                // smoothed top of the region: x, top_y_mm, z of the measurements
  bool updated = false;          // this frame
  std::uint32_t born_frame = 0;  // tracker frame it was born on
  std::uint32_t updated_frame = 0;  // tracker frame of its last measurement update
  Vec3Mm measured_mm;            // its position right after that update
  std::int32_t rgb_q4[3] = {0, 0, 0};  // smoothed mean colour of its measurements, 1/16 level
  bool has_colour = false;
  EkfState<Q24> ekf;
  Vec3Mm position_mm() const {
    return {static_cast<std::int32_t>(ekf.x[0].round_int()), static_cast<std::int32_t>(ekf.x[2].round_int()),
            static_cast<std::int32_t>(ekf.x[4].round_int())};
  }
};

// Thread safety: one thread. All storage is inside the object; nothing allocates.
// Full table: a measurement that would start a new track while all kMaxTracks rows are in use
// is not tracked (counted in table_full()). Re-identification: a confirmed track that dies of
// misses is kept for reid_frames in a table of kMaxTracks records (when full, the oldest is
// replaced); a track confirmed within reid_mm of where a kept one would be by now (last position
// moved on at its last velocity) takes that one's id instead of a new one (counted in reidentified()).
// Take-over: a confirmed track predicted only, which the filter cannot bring back to its person
// because the person changed course (a U-turn: the prediction runs on out of the gate while the
// person walks back), is not yet dead when its person's new track is confirmed. When a track is
// confirmed within takeover_mm of where a coasting confirmed track may be (on the segment from
// where it was last measured to its prediction now), that track has had no measurement since
// before the new one was born (so the two never saw two people at once), and no other confirmed
// track is within takeover_mm of the new one (a crowd: it may be someone who came out from
// behind), the new track's state moves into the coasting track's row: the person keeps their id
// and the counter sees one track (counted in taken_over()). Nearest first.
class Tracker {
 public:
  [[nodiscard]] bool init(const TrackParams& p, const StereoGeometry& g, double fps);
  // One frame: predict every track, gate, assign optimally, update, birth and death.
  void step(const Measurement* meas, int n_meas);
  void reset();
  // Before step(): where each confirmed track measured within the last max_misses frames will be
  // predicted in it (the same prediction step() makes). Returns how many were written (<= capacity).
  int predictions(TrackPrediction* out, int capacity, int max_misses) const;
  const Track& track(int i) const { return tracks_[i]; }
  static constexpr int capacity() { return hc::cap::kMaxTracks; }
  std::uint32_t table_full() const { return table_full_; }
  std::uint32_t ambiguous() const { return ambiguous_; }      // predict-only updates (shared measurement)
  std::uint32_t bad_covariance() const { return bad_cov_; }   // tracks dropped for a non-PD S
  std::uint32_t reidentified() const { return reid_; }        // confirmations that took a lost track's id
  std::uint32_t taken_over() const { return takeover_; }      // confirmations that continued a coasting track
  const EkfModel<Q24>& model() const { return model_; }

 private:
  std::int64_t colour_cost(const Track& t, const Measurement& m) const;
  struct Lost {
    std::uint32_t id = 0;  // 0 = empty
    std::int32_t age = 0;  // frames since it died
    Q24 x[6];              // state when it died
  };
  void keep_lost(const Track& t);
  void keep_on_floor(Track& t) const;
  std::uint32_t take_lost_id(const Track& t);
  int coasting_owner(const Track& t) const;
  Lost lost_[hc::cap::kMaxTracks];
  static constexpr int kCols = hc::cap::kMaxMeasurements + hc::cap::kMaxTracks;
  TrackParams p_;
  EkfModel<Q24> model_{};
  Q24 gate2_, birth_gate2_;
  std::uint32_t next_id_ = 1;
  std::uint32_t table_full_ = 0, ambiguous_ = 0, bad_cov_ = 0, reid_ = 0, takeover_ = 0;
  std::uint32_t frame_ = 0;  // steps so far
  Track tracks_[hc::cap::kMaxTracks];
  bool gated_[hc::cap::kMaxTracks][hc::cap::kMaxMeasurements];
  bool near_[hc::cap::kMaxTracks][hc::cap::kMaxMeasurements];  // within the birth gate: no birth there
  std::int64_t cost_[hc::cap::kMaxTracks * kCols];
  int row_track_[hc::cap::kMaxTracks];
  int row_to_col_[hc::cap::kMaxTracks];
  Assignment<hc::cap::kMaxTracks, kCols> assign_;
};

}  // namespace hc::fw
