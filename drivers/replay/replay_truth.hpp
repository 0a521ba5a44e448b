// drivers/replay/replay_truth.hpp — reads a replay directory's calib.ini and its truth/ files (tests, `headcount eval`).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hal/camera.hpp"

namespace hc::drivers {

// DIR/calib.ini. Configuration/tool time: allocates.
struct ReplayCalib {
  hal::CameraInfo info;  // width, height, focal_px, cx, cy, baseline_mm, fps (format: rgb8 unless bayer)
  std::string bayer;     // "" for RGB/grey frames, else the mosaic pattern (RGGB, BGGR, GRBG, GBRG)
};
// Required keys: width, height, focal_px, cx, cy, baseline_mm; fps defaults to 0 (unknown).
// Unknown keys are ignored (forward compatible); a malformed line is an error "FILE:LINE: why".
bool read_calib(const std::string& dir, ReplayCalib& out, std::string& err);
bool parse_calib_text(const std::string& text, const std::string& origin, ReplayCalib& out, std::string& err);

// Number of consecutive frames DIR/left/000000.EXT, 000001.EXT, ... that exist (EXT = png, ppm or
// pgm, fixed by frame 0) and have a right/ partner. ext_out = ".png" etc.
std::uint32_t count_replay_frames(const std::string& dir, std::string& ext_out);

// One row of truth/tracks.csv: a person's centre of gravity in the camera frame and their image box.
struct TruthTrack {
  std::uint32_t frame = 0;
  std::int32_t id = 0;
  double x_mm = 0, y_mm = 0, z_mm = 0;  // centre of gravity, camera frame of the paper
  double u = 0, v = 0;                  // its projection in the left image, pixels
  std::int32_t bbox_x = 0, bbox_y = 0, bbox_w = 0, bbox_h = 0;  // visible box in the left image, pixels
};
// One row of truth/events.csv: a crossing of a count line by the counting rule of firmware/counting.hpp.
struct TruthEvent {
  std::uint32_t frame = 0;
  std::int32_t id = 0;
  std::string line;
  bool in = true;  // direction "in" (true) or "out"
};
// One row of truth/zones.csv: occupancy of a zone (people whose CoG is inside the box).
struct TruthZone {
  std::uint32_t frame = 0;
  std::string zone;
  std::int32_t occupancy = 0;
};

// Each reads DIR/truth/<file>, checks the header exactly, and fails with "FILE:LINE: why".
bool read_truth_tracks(const std::string& dir, std::vector<TruthTrack>& out, std::string& err);
bool read_truth_events(const std::string& dir, std::vector<TruthEvent>& out, std::string& err);
bool read_truth_zones(const std::string& dir, std::vector<TruthZone>& out, std::string& err);
// truth/disparity/NNNNNN.pgm (disparity x 16, 0 unknown) and truth/shadow/NNNNNN.pgm (CDnet 0/50/255).
bool read_truth_disparity(const std::string& dir, std::uint32_t frame, int& width, int& height,
                          std::vector<std::uint16_t>& disparity_q4, std::string& err);
bool read_truth_shadow(const std::string& dir, std::uint32_t frame, int& width, int& height,
                       std::vector<std::uint8_t>& labels, std::string& err);
// truth/ids/NNNNNN.pgm: the id of the person seen at each left pixel, 0 for none.
bool read_truth_ids(const std::string& dir, std::uint32_t frame, int& width, int& height,
                    std::vector<std::uint16_t>& ids, std::string& err);

inline constexpr const char* kTracksHeader = "frame,id,x_mm,y_mm,z_mm,u,v,bbox_x,bbox_y,bbox_w,bbox_h";
inline constexpr const char* kEventsHeader = "frame,id,line,direction";
inline constexpr const char* kZonesHeader = "frame,zone,occupancy";
inline constexpr std::uint8_t kCdnetStatic = 0;
inline constexpr std::uint8_t kCdnetShadow = 50;
inline constexpr std::uint8_t kCdnetMoving = 255;

}  // namespace hc::drivers
