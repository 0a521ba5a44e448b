// drivers/rectify/rectify_camera.cpp — RectifyingCamera and DistortingCamera.
#include "rectify/rectify_camera.hpp"

namespace hc::drivers {

namespace {

void setup_buffer(hal::ImageBuffer& b, std::vector<std::uint8_t>& store, const hal::CameraInfo& info) {
  const std::uint32_t bpp = hal::bytes_per_pixel(info.format);
  store.assign(static_cast<std::size_t>(info.width) * info.height * bpp, 0);
  b.data = store.data();
  b.capacity_bytes = static_cast<std::uint32_t>(store.size());
  b.width = info.width;
  b.height = info.height;
  b.stride_bytes = info.width * bpp;
  b.format = info.format;
}

bool fits(const hal::ImageBuffer& b, const hal::CameraInfo& info) {
  const std::uint32_t row = info.width * hal::bytes_per_pixel(info.format);
  return b.data && b.stride_bytes >= row && b.capacity_bytes >= b.stride_bytes * (info.height - 1u) + row;
}

void copy_meta(const hal::StereoFrame& from, hal::StereoFrame& to, const hal::CameraInfo& info) {
  to.timestamp_us = from.timestamp_us;
  to.sequence = from.sequence;
  to.dropped = from.dropped;
  for (hal::ImageBuffer* b : {&to.left, &to.right}) {
    b->width = info.width;
    b->height = info.height;
    b->format = info.format;
  }
}

}  // namespace

hal::Status RectifyingCamera::prepare() {
  hal::Status s = inner_->info(raw_info_);
  if (s != hal::Status::ok) return s;
  if (calib_.width == 0 && calib_.height == 0) {
    calib_.width = raw_info_.width;
    calib_.height = raw_info_.height;
  }
  if (calib_.width != raw_info_.width || calib_.height != raw_info_.height) return hal::Status::bad_format;
  std::string err;
  if (!compute_rectification(calib_, rect_, err)) return hal::Status::bad_format;
  build_rectify_map(calib_, rect_, 0, map1_);
  build_rectify_map(calib_, rect_, 1, map2_);
  setup_buffer(raw_.left, raw_left_, raw_info_);
  setup_buffer(raw_.right, raw_right_, raw_info_);
  prepared_ = true;
  return hal::Status::ok;
}

hal::Status RectifyingCamera::open() {
  if (!prepared_) {
    hal::Status s = prepare();
    if (s != hal::Status::ok) return s;
  }
  return inner_->open();
}

hal::Status RectifyingCamera::info(hal::CameraInfo& out) const {
  hal::Status s = inner_->info(out);
  if (s != hal::Status::ok) return s;
  if (!prepared_) {
    // Geometry is known without opening the device: compute it on a copy.
    StereoCalibration c = calib_;
    if (c.width == 0 && c.height == 0) {
      c.width = out.width;
      c.height = out.height;
    }
    Rectification r;
    std::string err;
    if (!compute_rectification(c, r, err)) return hal::Status::bad_format;
    out.focal_px = r.focal_px;
    out.cx_px = r.cx_px;
    out.cy_px = r.cy_px;
    out.baseline_mm = r.baseline;
    return hal::Status::ok;
  }
  out.focal_px = rect_.focal_px;
  out.cx_px = rect_.cx_px;
  out.cy_px = rect_.cy_px;
  out.baseline_mm = rect_.baseline;
  return hal::Status::ok;
}

hal::Status RectifyingCamera::grab(hal::StereoFrame& into, std::uint32_t timeout_ms) {
  if (!prepared_) return hal::Status::no_device;
  if (!fits(into.left, raw_info_) || !fits(into.right, raw_info_)) return hal::Status::no_space;
  hal::Status s = inner_->grab(raw_, timeout_ms);
  if (s != hal::Status::ok) return s;
  const int ch = static_cast<int>(hal::bytes_per_pixel(raw_info_.format));
  map1_.apply(raw_.left.data, raw_.left.stride_bytes, into.left.data, into.left.stride_bytes, ch);
  map2_.apply(raw_.right.data, raw_.right.stride_bytes, into.right.data, into.right.stride_bytes, ch);
  copy_meta(raw_, into, raw_info_);
  return hal::Status::ok;
}

hal::Status DistortingCamera::open() {
  if (!prepared_) {
    hal::Status s = inner_->info(src_info_);
    if (s != hal::Status::ok) return s;
    if (calib_.width == 0 && calib_.height == 0) {
      calib_.width = src_info_.width;
      calib_.height = src_info_.height;
    }
    if (calib_.width != src_info_.width || calib_.height != src_info_.height) return hal::Status::bad_format;
    Rectification r;
    std::string err;
    if (!compute_rectification(calib_, r, err)) return hal::Status::bad_format;
    build_distort_map(calib_, r, 0, src_info_.focal_px, src_info_.cx_px, src_info_.cy_px, map1_);
    build_distort_map(calib_, r, 1, src_info_.focal_px, src_info_.cx_px, src_info_.cy_px, map2_);
    setup_buffer(src_.left, src_left_, src_info_);
    setup_buffer(src_.right, src_right_, src_info_);
    prepared_ = true;
  }
  return inner_->open();
}

hal::Status DistortingCamera::info(hal::CameraInfo& out) const {
  hal::Status s = inner_->info(out);
  if (s != hal::Status::ok) return s;
  out.focal_px = calib_.K1[0];
  out.cx_px = calib_.K1[2];
  out.cy_px = calib_.K1[5];
  return hal::Status::ok;
}

hal::Status DistortingCamera::grab(hal::StereoFrame& into, std::uint32_t timeout_ms) {
  if (!prepared_) return hal::Status::no_device;
  if (!fits(into.left, src_info_) || !fits(into.right, src_info_)) return hal::Status::no_space;
  hal::Status s = inner_->grab(src_, timeout_ms);
  if (s != hal::Status::ok) return s;
  const int ch = static_cast<int>(hal::bytes_per_pixel(src_info_.format));
  map1_.apply(src_.left.data, src_.left.stride_bytes, into.left.data, into.left.stride_bytes, ch);
  map2_.apply(src_.right.data, src_.right.stride_bytes, into.right.data, into.right.stride_bytes, ch);
  copy_meta(src_, into, src_info_);
  return hal::Status::ok;
}

}  // namespace hc::drivers
