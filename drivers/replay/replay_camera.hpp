// drivers/replay/replay_camera.hpp — a StereoCamera that plays a replay directory (docs/replay-format.md) frame-exact.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "imageio/image_io.hpp"
#include "replay/replay_truth.hpp"

namespace hc::drivers {

// Plays DIR/left/NNNNNN.png + DIR/right/NNNNNN.png in order into the caller's buffers, then
// returns end_of_stream (or starts again at frame 0 when `loop`). realtime: paced at calib.ini's
// fps on `clock` (fps 0 = as fast as possible); otherwise as fast as grab() is called.
// Raw frames (calib.ini `bayer = ...`) are demosaiced (bilinear) into RGB at grab().
// frame.sequence = the frame's file number (0-based) on the first pass; timestamp_us = the
// stream's own time, frame_index * 1e6 / fps (the clock's time when fps is 0).
// Thread safety: one thread. open() allocates (path buffer, Bayer scratch, the decoder arena of
// an ImageReader); grab() allocates nothing, libpng and zlib included.
class ReplayCamera final : public hal::StereoCamera {
 public:
  ReplayCamera(std::string dir, bool realtime, bool loop, hal::PixelFormat format, hal::Clock& clock)
      : dir_(std::move(dir)), realtime_(realtime), loop_(loop), format_(format), clock_(clock) {}
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override;
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override;
  const char* name() const override { return "replay"; }

  std::uint32_t frame_count() const { return frames_; }
  std::uint32_t next_frame() const { return next_; }
  // The reason for the last failed open()/grab() ("" when none); also counted in read_errors().
  const std::string& last_error() const { return error_; }
  std::uint32_t read_errors() const { return read_errors_; }
  const ReplayCalib& calib() const { return calib_; }

 private:
  hal::Status read_side(const char* side, hal::ImageBuffer& buf);
  void demosaic_into(hal::ImageBuffer& buf) const;

  std::string dir_;
  bool realtime_;
  bool loop_;
  hal::PixelFormat format_;
  hal::Clock& clock_;
  ReplayCalib calib_;
  std::string ext_;
  std::uint32_t frames_ = 0;
  std::uint32_t next_ = 0;       // file number grab() reads next
  std::uint32_t sequence_ = 0;   // frames delivered since open()
  std::uint64_t start_us_ = 0;   // clock time of the first grab (realtime pacing)
  bool opened_ = false;
  std::unique_ptr<char[]> path_;  // DIR/left/NNNNNN.ext, rewritten in place per frame
  std::size_t path_cap_ = 0;
  std::unique_ptr<std::uint8_t[]> raw_;
  std::unique_ptr<ImageReader> reader_;  // one Bayer frame (width*height) when calib_.bayer is set
  std::string error_;
  std::uint32_t read_errors_ = 0;
};

// Bilinear demosaic of a Bayer mosaic (pattern "RGGB", "BGGR", "GRBG", "GBRG") into RGB8 or gray8.
// raw has `width` bytes per row; dst rows are `dst_stride` bytes. No allocation.
void demosaic_bayer(const std::uint8_t* raw, int width, int height, const char* pattern, hal::PixelFormat format,
                    std::uint8_t* dst, std::size_t dst_stride);

}  // namespace hc::drivers
