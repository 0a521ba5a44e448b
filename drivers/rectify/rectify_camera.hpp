// drivers/rectify/rectify_camera.hpp — camera wrappers: rectify a raw stereo camera, or distort a rectified one.
#pragma once
#include <memory>
#include <vector>

#include "hal/camera.hpp"
#include "rectify/rectify.hpp"

namespace hc::drivers {

// Grabs raw (distorted, unrectified) frames from `inner` into its own buffers and remaps them
// into the caller's: the caller sees a rectified pair with the geometry of compute_rectification.
// Tables and raw buffers are built on the first open() (allocates); reopen reuses them; grab()
// allocates nothing. open() returns bad_format when the inner camera's size differs from the
// calibration's (a calibration without image size takes the camera's).
class RectifyingCamera final : public hal::StereoCamera {
 public:
  RectifyingCamera(std::unique_ptr<hal::StereoCamera> inner, const StereoCalibration& calib)
      : inner_(std::move(inner)), calib_(calib) {}
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override;
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override { inner_->close(); }
  const char* name() const override { return inner_->name(); }
  const Rectification& rectification() const { return rect_; }
  const RemapTable& map(int which) const { return which == 0 ? map1_ : map2_; }

 private:
  hal::Status prepare();
  std::unique_ptr<hal::StereoCamera> inner_;
  StereoCalibration calib_;
  Rectification rect_;
  hal::CameraInfo raw_info_;
  RemapTable map1_, map2_;
  std::vector<std::uint8_t> raw_left_, raw_right_;
  hal::StereoFrame raw_;
  bool prepared_ = false;
};

// The simulator's "unrectified, lens-distorted" mode: warps the rectified pair from `inner`
// (whose CameraInfo gives its pinhole geometry) into what cameras with `calib`'s K, D and R
// would see. rectify(distort(x)) = x within interpolation error. Same buffer rules as above.
class DistortingCamera final : public hal::StereoCamera {
 public:
  DistortingCamera(std::unique_ptr<hal::StereoCamera> inner, const StereoCalibration& calib)
      : inner_(std::move(inner)), calib_(calib) {}
  hal::Status open() override;
  hal::Status info(hal::CameraInfo& out) const override;  // the raw cameras: K1's focal, centre
  hal::Status grab(hal::StereoFrame& into, std::uint32_t timeout_ms) override;
  void close() override { inner_->close(); }
  const char* name() const override { return inner_->name(); }

 private:
  std::unique_ptr<hal::StereoCamera> inner_;
  StereoCalibration calib_;
  hal::CameraInfo src_info_;
  RemapTable map1_, map2_;
  std::vector<std::uint8_t> src_left_, src_right_;
  hal::StereoFrame src_;
  bool prepared_ = false;
};

}  // namespace hc::drivers
