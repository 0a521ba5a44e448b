// drivers/dc1394/dc1394_camera.hpp — Bumblebee2-class IIDC stereo camera over libdc1394 (IEEE1394 or USB).
#pragma once
#include <cstdint>
#include <vector>

#include "decode/decode.hpp"
#include "hal/camera.hpp"

struct __dc1394_camera;
struct __dc1394_t;

namespace hc::drivers {

struct Dc1394Options {
  std::uint64_t guid = 0;       // 0 = the first camera found
  bool bayer_auto = true;       // read the pattern from the camera's BAYER_TILE_MAPPING register
  decode::Bayer bayer = decode::Bayer::none;  // used when !bayer_auto
  int format7_mode = 3;         // Bumblebee2: Format7 mode 3 = stereo-interleaved 16-bit
  bool mono16 = false;          // coding: false = RAW16 (colour sensors), true = MONO16
  int dma_buffers = 4;          // libdc1394 DMA ring, set up at open and requeued
  int iso_speed_mbps = 400;     // 400 (IEEE1394a) or 800 (1394b operation mode)
  hal::CameraInfo info;         // width/height (640x480 or 320x240), format, fps, geometry
};

// The device path: open() enumerates, picks by GUID, sets Format7 (ROI = info.width x height,
// recommended packet size), sets up the DMA ring and starts transmission; returns no_device when
// libdc1394 cannot start (no /dev/fw*, no USB IIDC camera) or the GUID is absent. grab() polls the
// capture descriptor up to timeout_ms, dequeues one frame, deinterleaves (byte 0 = right,
// byte 1 = left), demosaics (integer bilinear) into the caller's buffers and requeues it.
// A corrupt frame is requeued, counted and reported as timeout. Timestamps are the driver's
// (microseconds, from the DMA completion). Nothing is allocated after open().
class Dc1394Camera final : public hal::StereoCamera {
 public:
  explicit Dc1394Camera(const Dc1394Options& opt) : opt_(opt) {}
  ~Dc1394Camera() override { close(); }
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override {
    out = opt_.info;
    return hal::Status::ok;
  }
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override;
  const char* name() const override { return "dc1394"; }

  std::uint32_t corrupt_frames() const { return corrupt_frames_; }
  decode::Bayer bayer_in_use() const { return bayer_; }
  std::uint64_t guid_in_use() const { return guid_; }

 private:
  Dc1394Options opt_;
  __dc1394_t* ctx_ = nullptr;
  __dc1394_camera* cam_ = nullptr;
  bool capturing_ = false;
  int fd_ = -1;
  decode::Bayer bayer_ = decode::Bayer::none;
  std::uint64_t guid_ = 0;
  std::vector<std::uint8_t> plane_l_, plane_r_, rgb_tmp_;  // sized at open()
  std::uint32_t sequence_ = 0;
  std::uint64_t last_ts_us_ = 0;
  std::uint32_t corrupt_frames_ = 0;
};

}  // namespace hc::drivers
