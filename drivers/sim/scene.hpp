// drivers/sim/scene.hpp — the simulated two-floor atrium: static geometry, people, light, rendering, ground truth.
#pragma once
#include <cstdint>
#include <algorithm>
#include <memory>
#include <string>

#include "hal/camera.hpp"
#include "sim/scenario.hpp"
#include "sim/truth_rules.hpp"

namespace hc::drivers::sim {

inline constexpr int kMaxPeople = 64;  // people in the scene at once; arrivals beyond are dropped (counted)
inline constexpr int kMaxSimLines = 8;
inline constexpr int kMaxSimZones = 8;
inline constexpr std::uint8_t kLabelStatic = 0;  // CDnet labels of truth/shadow
inline constexpr std::uint8_t kLabelShadow = 50;
inline constexpr std::uint8_t kLabelMoving = 255;
inline constexpr std::uint8_t kShadowLabelMin = 64;  // shadow cover (of 255) from which a pixel is labelled shadow

// The atrium layout, world frame (scenario.hpp), millimetres.
inline constexpr double kGalleryZ = 4000;      // gallery floor height above the ground floor
inline constexpr double kGalleryEdgeX = -1500;  // gallery for X < this, ground floor for X > this
inline constexpr double kRightWallX = 6000;
inline constexpr double kLeftWallX = -9000;
inline constexpr double kFarWallY = 18000;
inline constexpr double kRampY0 = 15000;  // ramp between the floors: Y in [kRampY0, kFarWallY],
inline constexpr double kRampX1 = 2500;   // X in [kGalleryEdgeX, kRampX1], rising toward -X
inline constexpr double kRailTopZ = 5000;

// Floor height (mm) under world point (X, Y): 0 ground, kGalleryZ gallery, in between on the ramp.
double floor_height_mm(double x_mm, double y_mm);

struct Person {
  bool active = false;
  std::int32_t id = 0;
  int route = 0;
  int dir = 1;             // +1 along the route, -1 against it
  double s_mm = 0;         // arc length along the route
  double lateral_mm = 0;   // offset to the left of the route direction
  double speed_mmps = 0;
  double height_mm = 1700;
  double width = 1;        // body width factor (0.8 .. 1.25)
  double phase = 0;        // gait phase, radians
  double dwell_at_mm = -1; // arc length where the person stops (-1: no stop)
  std::int32_t dwell_frames = 0;
  double uturn_at_mm = -1; // arc length where the person turns back (-1: no U-turn)
  std::uint8_t shirt[3] = {}, trousers[3] = {}, hair[3] = {};
  // derived each frame: world foot point, heading, camera-frame CoG and head top
  double fx = 0, fy = 0, fz = 0, hx = 1, hy = 0;
  double cog_cam[3] = {}, head_cam[3] = {};
  std::int8_t side[kMaxSimLines] = {};
};

// Truth of one person in the last rendered left image.
struct PersonTruth {
  std::int32_t id = 0;
  double cog_mm[3] = {};   // centre of gravity, camera frame
  double head_mm[3] = {};  // head top, camera frame
  double u = 0, v = 0;     // CoG projected into the left image
  std::int32_t bbox_x = 0, bbox_y = 0, bbox_w = 0, bbox_h = 0;  // visible pixels' box (w = 0: not visible)
  std::int32_t visible_px = 0;
  std::int32_t height_mm = 0;
};

struct CrossingEvent {
  std::int32_t id = 0;
  int line = 0;
  bool in = true;
};

// Ownership: allocates every buffer in init(); step()/render() allocate nothing.
// Thread safety: one thread. Floating point is used per frame for people motion and ray casting
// (the simulator stands in for the camera; it is not firmware).
class Scene {
 public:
  // false with err when the geometry is unusable. `info` gives the image geometry.
  bool init(const Scenario& sc, const hal::CameraInfo& info, std::uint64_t seed, std::string& err);
  // Back to frame 0 with the initial people (same seed = same sequence). No allocation.
  void reset();
  // Advances people by one frame and evaluates lines and zones.
  void step();
  // Renders the current state into left/right (RGB8 or gray8, sized as init's info).
  // With truth enabled also fills disparity_q4(), labels() and person_ids() for the left image.
  void render(hal::ImageBuffer& left, hal::ImageBuffer& right);
  void set_truth(bool on) { truth_ = on; }

  std::uint32_t frame() const { return frame_; }  // frames stepped since reset (the current frame index)
  const hal::CameraInfo& info() const { return info_; }
  int line_count() const { return nlines_; }
  const LineGeom& line(int i) const { return lines_[i]; }
  const char* line_name(int i) const { return line_names_[i]; }
  int zone_count() const { return nzones_; }
  const ZoneBox& zone(int i) const { return zones_[i]; }
  const char* zone_name(int i) const { return zone_names_[i]; }
  int zone_occupancy(int i) const { return zone_occ_[i]; }
  // Events of the last step() (at most kMaxPeople * kMaxSimLines).
  int event_count() const { return nevents_; }
  const CrossingEvent& event(int i) const { return events_[i]; }
  // People truth of the last render() with truth on.
  int truth_count() const { return ntruth_; }
  const PersonTruth& truth(int i) const { return ptruth_[i]; }
  const std::uint16_t* disparity_q4() const { return tdisp_.get(); }
  const std::uint8_t* labels() const { return tlabel_.get(); }
  const std::uint16_t* person_ids() const { return tids_.get(); }
  // Depth along the optical axis (mm) of left pixel i in the last render: the person or the
  // static surface seen there (0xFFFF: nothing). disparity_q4 = round(16 f b / depth).
  std::uint16_t depth_left_mm(std::size_t i) const {
    return view_[0].owner[i] != 0 ? view_[0].pdepth[i] : view_[0].depth[i];
  }
  // The static (person-free, unshadowed, gain 1, noise-free) colour of left pixel i, channel c.
  std::uint8_t static_left(std::size_t i, int c) const { return view_[0].lit[3 * i + static_cast<std::size_t>(c)]; }
  std::uint32_t dropped_arrivals() const { return dropped_; }
  int active_people() const;
  const Person& person(int slot) const { return people_[slot]; }
  // Camera-frame point of a world point, and back (configuration/truth use).
  void world_to_cam(const double w[3], double c[3]) const;
  // The gain applied to the current frame (drift and steps).
  double current_gain() const;
  // site.conf text: the scenario's lines and zones in the appliance's keys (camera frame, mm).
  std::string site_conf_text() const;

 private:
  struct View {
    std::unique_ptr<std::uint8_t[]> lit, shad;  // 3 per pixel: static colour in sun and in full shadow
    std::unique_ptr<std::int32_t[]> wpos;       // 3 per pixel: world surface point, mm
    std::unique_ptr<std::uint8_t[]> surf;       // surface kind (0 nothing, 1 ground, 2 gallery, 3 ramp, 4 wall)
    std::unique_ptr<std::uint16_t[]> depth;     // static depth along the axis, mm (0xFFFF: nothing)
    std::unique_ptr<std::uint8_t[]> shadow;     // per frame: 0..255 sun blocked
    std::unique_ptr<std::uint16_t[]> pdepth;    // per frame: person depth, mm
    std::unique_ptr<std::uint8_t[]> owner;      // per frame: person slot + 1
    double origin[3] = {};                      // camera centre, world
    std::uint32_t noise_offset = 0;
  };
  void build_view(View& v, double origin_x_cam);
  void spawn(bool anywhere);
  void spawn_one(int route, int dir, double s_mm, double lateral_mm, double speed_mmps, double height_mm);
  void update_derived(Person& p);
  void render_view(View& v, hal::ImageBuffer& out, bool is_left);
  void shadow_person(View& v, const Person& p);
  void draw_person(View& v, int slot, hal::ImageBuffer& out, bool is_left, std::uint32_t gain_q8);
  bool project(const double w[3], double origin_x_cam, double& u, double& v, double& z) const;
  std::uint64_t rnd();
  double uniform(double lo, double hi);
  // The personal-space rule (Scenario::personal_space_mm) for p about to move to arc length new_s:
  // false when p should wait (someone ahead walking the same way); may change p.lateral_mm (sidestep).
  bool make_way(Person& p, double new_s);

  Scenario sc_;
  hal::CameraInfo info_;
  std::uint64_t seed_ = 1, rng_ = 1;
  int w_ = 0, h_ = 0;
  double sim_fps_ = 30;  // simulated time step = 1 / sim_fps_ (30 when info.fps is 0)
  double cam_[3] = {}, ax_[3] = {}, ay_[3] = {}, az_[3] = {};  // camera centre and axes in world
  double sun_[3] = {};                                         // unit vector toward the sun, world
  std::unique_ptr<float[]> dir_;                               // 3 per pixel: world ray with unit camera-z
  View view_[2];
  std::unique_ptr<std::int8_t[]> noise_;
  std::unique_ptr<std::uint16_t[]> tdisp_, tids_;
  std::unique_ptr<std::uint8_t[]> tlabel_;
  double fb16_ = 0;  // focal_px * baseline_mm * 16: disparity_q4 = fb16_ / depth_mm
  double amb_[3] = {}, sunc_[3] = {};  // ambient and sun colour (linear, 1 = full scale)
  std::unique_ptr<std::uint16_t[]> bgdisp_;  // static disparity x16 of the left view
  std::int32_t pbox_[kMaxPeople][4] = {};   // per slot: projected box in the left view (x0, y0, x1, y1)
  Person people_[kMaxPeople];
  std::int32_t next_id_ = 1;
  std::uint32_t frame_ = 0;
  std::uint32_t dropped_ = 0;
  bool truth_ = false;
  LineGeom lines_[kMaxSimLines];
  char line_names_[kMaxSimLines][24] = {};
  int nlines_ = 0;
  ZoneBox zones_[kMaxSimZones];
  char zone_names_[kMaxSimZones][24] = {};
  int zone_occ_[kMaxSimZones] = {};
  int nzones_ = 0;
  CrossingEvent events_[kMaxPeople * kMaxSimLines];
  int nevents_ = 0;
  PersonTruth ptruth_[kMaxPeople];
  int ntruth_ = 0;
};

}  // namespace hc::drivers::sim
