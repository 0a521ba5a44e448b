// drivers/replay/replay_writer.hpp — writes the replay format (docs/replay-format.md): calib.ini, left/, right/, site.conf.
#pragma once
#include <cstdint>
#include <string>

#include "hal/camera.hpp"

namespace hc::drivers {

// "000123" for frame 123: the six-digit, 0-based file stem every per-frame file uses.
std::string replay_frame_name(std::uint32_t index);
// mkdir -p. false with err = "PATH: reason" on failure.
bool make_directories(const std::string& dir, std::string& err);

// Used by `headcount sim`, `headcount record` and `headcount decode`. Allocates (tool use).
class ReplayWriter {
 public:
  // Creates DIR, DIR/left, DIR/right and writes DIR/calib.ini from `info` (bayer: "" or the
  // pattern name written as `bayer = RGGB` when frames are raw). false with err on failure.
  bool open(const std::string& dir, const hal::CameraInfo& info, std::string& err, const std::string& bayer = "");
  // Writes DIR/left/NNNNNN.png and DIR/right/NNNNNN.png, NNNNNN = frames written so far.
  bool write_frame(const hal::StereoFrame& frame, std::string& err);
  // DIR/site.conf: count lines and zones in the appliance's config syntax.
  bool write_site_conf(const std::string& text, std::string& err);
  std::uint32_t frames_written() const { return frames_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::uint32_t frames_ = 0;
};

}  // namespace hc::drivers
