// drivers/dc1394/dc1394_camera.cpp — libdc1394 Format7 stereo-interleaved capture, deinterleave, demosaic.
#include "dc1394/dc1394_camera.hpp"

#include <dc1394/dc1394.h>
#include <poll.h>

#include <cstdio>
#include <cstring>

namespace hc::drivers {

namespace {

constexpr std::uint64_t kBayerTileMappingRegister = 0x1040;  // Point Grey: 4 ASCII chars, e.g. "RGGB"

// libdc1394 prints every error to stderr by default; on a machine without a camera that is
// one line per reopen attempt. Errors are reported once per message instead.
void quiet_log(dc1394log_t type, const char* message, void*) {
  static char last[128];
  if (std::strncmp(last, message, sizeof last - 1) == 0) return;
  std::snprintf(last, sizeof last, "%s", message);
  std::fprintf(stderr, "dc1394 %s: %s\n", type == DC1394_LOG_ERROR ? "error" : "warning", message);
}

}  // namespace

hal::Status Dc1394Camera::open() {
  close();
  const int w = opt_.info.width, h = opt_.info.height;
  if (w < 2 || h < 2 || opt_.format7_mode < 0 || opt_.format7_mode > 7 || opt_.dma_buffers < 2)
    return hal::Status::invalid_argument;
  dc1394_log_register_handler(DC1394_LOG_ERROR, quiet_log, nullptr);
  dc1394_log_register_handler(DC1394_LOG_WARNING, quiet_log, nullptr);
  ctx_ = dc1394_new();
  if (!ctx_) return hal::Status::no_device;
  dc1394camera_list_t* list = nullptr;
  if (dc1394_camera_enumerate(ctx_, &list) != DC1394_SUCCESS || !list) {
    close();
    return hal::Status::no_device;
  }
  int unit = -1;
  for (std::uint32_t i = 0; i < list->num; ++i) {
    if (opt_.guid == 0 || list->ids[i].guid == opt_.guid) {
      guid_ = list->ids[i].guid;
      unit = list->ids[i].unit;
      break;
    }
  }
  dc1394_camera_free_list(list);
  if (unit < 0) {
    close();
    return hal::Status::no_device;
  }
  cam_ = dc1394_camera_new_unit(ctx_, guid_, unit);
  if (!cam_) {
    close();
    return hal::Status::no_device;
  }
  auto fail = [&](hal::Status s) {
    close();
    return s;
  };
  if (opt_.iso_speed_mbps >= 800) {
    if (dc1394_video_set_operation_mode(cam_, DC1394_OPERATION_MODE_1394B) != DC1394_SUCCESS ||
        dc1394_video_set_iso_speed(cam_, DC1394_ISO_SPEED_800) != DC1394_SUCCESS)
      return fail(hal::Status::not_supported);
  } else if (dc1394_video_set_iso_speed(cam_, DC1394_ISO_SPEED_400) != DC1394_SUCCESS) {
    return fail(hal::Status::io_error);
  }
  const auto mode = static_cast<dc1394video_mode_t>(DC1394_VIDEO_MODE_FORMAT7_0 + opt_.format7_mode);
  if (dc1394_video_set_mode(cam_, mode) != DC1394_SUCCESS) return fail(hal::Status::not_supported);
  const dc1394color_coding_t coding = opt_.mono16 ? DC1394_COLOR_CODING_MONO16 : DC1394_COLOR_CODING_RAW16;
  if (dc1394_format7_set_roi(cam_, mode, coding, DC1394_USE_RECOMMENDED, 0, 0, static_cast<std::uint32_t>(w),
                             static_cast<std::uint32_t>(h)) != DC1394_SUCCESS)
    return fail(hal::Status::bad_format);
  bayer_ = opt_.bayer;
  if (opt_.bayer_auto) {
    std::uint32_t reg = 0;
    bayer_ = decode::Bayer::none;
    if (dc1394_get_control_register(cam_, kBayerTileMappingRegister, &reg) == DC1394_SUCCESS) {
      const char tile[4] = {static_cast<char>(reg >> 24), static_cast<char>(reg >> 16), static_cast<char>(reg >> 8),
                            static_cast<char>(reg)};
      if (!decode::parse_bayer(std::string_view(tile, 4), bayer_)) bayer_ = decode::Bayer::none;
    }
  }
  const std::size_t plane = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  plane_l_.assign(plane, 0);
  plane_r_.assign(plane, 0);
  rgb_tmp_.assign(opt_.info.format == hal::PixelFormat::gray8 && bayer_ != decode::Bayer::none ? plane * 3 : 0, 0);
  if (dc1394_capture_setup(cam_, static_cast<std::uint32_t>(opt_.dma_buffers), DC1394_CAPTURE_FLAGS_DEFAULT) !=
      DC1394_SUCCESS)
    return fail(hal::Status::busy);
  capturing_ = true;
  fd_ = dc1394_capture_get_fileno(cam_);
  if (dc1394_video_set_transmission(cam_, DC1394_ON) != DC1394_SUCCESS) return fail(hal::Status::io_error);
  sequence_ = 0;
  last_ts_us_ = 0;
  return hal::Status::ok;
}

hal::Status Dc1394Camera::grab(hal::StereoFrame& into, std::uint32_t timeout_ms) {
  if (!cam_ || !capturing_) return hal::Status::no_device;
  const int w = opt_.info.width, h = opt_.info.height;
  const std::uint32_t bpp = hal::bytes_per_pixel(opt_.info.format);
  const std::uint32_t row = static_cast<std::uint32_t>(w) * bpp;
  for (hal::ImageBuffer* b : {&into.left, &into.right}) {
    if (!b->data || b->stride_bytes < row || b->capacity_bytes < b->stride_bytes * static_cast<std::uint32_t>(h - 1) + row)
      return hal::Status::no_space;
  }
  if (fd_ >= 0) {
    pollfd p{fd_, POLLIN, 0};
    const int n = ::poll(&p, 1, static_cast<int>(timeout_ms));
    if (n == 0) return hal::Status::timeout;
    if (n < 0) return hal::Status::timeout;  // EINTR: the caller retries
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) return hal::Status::no_device;
  }
  dc1394video_frame_t* frame = nullptr;
  if (dc1394_capture_dequeue(cam_, DC1394_CAPTURE_POLICY_POLL, &frame) != DC1394_SUCCESS) return hal::Status::no_device;
  if (!frame) return hal::Status::timeout;
  const bool short_frame = frame->image_bytes < static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) * 2u ||
                           frame->size[0] != static_cast<std::uint32_t>(w) || frame->size[1] != static_cast<std::uint32_t>(h);
  if (short_frame || dc1394_capture_is_frame_corrupt(cam_, frame) == DC1394_TRUE) {
    ++corrupt_frames_;
    (void)dc1394_capture_enqueue(cam_, frame);
    return hal::Status::timeout;
  }
  const std::size_t stride = frame->stride ? frame->stride : static_cast<std::size_t>(w) * 2u;
  decode::deinterleave_bb2(frame->image, stride, w, h, plane_l_.data(), static_cast<std::size_t>(w), plane_r_.data(),
                           static_cast<std::size_t>(w));
  const std::uint64_t ts_us = frame->timestamp;
  (void)dc1394_capture_enqueue(cam_, frame);

  const std::uint8_t* planes[2] = {plane_l_.data(), plane_r_.data()};
  hal::ImageBuffer* outs[2] = {&into.left, &into.right};
  for (int i = 0; i < 2; ++i) {
    hal::ImageBuffer& o = *outs[i];
    if (opt_.info.format == hal::PixelFormat::rgb8) {
      decode::demosaic_bilinear(planes[i], static_cast<std::size_t>(w), w, h, bayer_, o.data, o.stride_bytes);
    } else if (bayer_ == decode::Bayer::none) {
      for (int y = 0; y < h; ++y)
        std::memcpy(o.data + static_cast<std::size_t>(y) * o.stride_bytes, planes[i] + static_cast<std::size_t>(y) * w,
                    static_cast<std::size_t>(w));
    } else {
      decode::demosaic_bilinear(planes[i], static_cast<std::size_t>(w), w, h, bayer_, rgb_tmp_.data(),
                                static_cast<std::size_t>(w) * 3u);
      decode::rgb_to_grey(rgb_tmp_.data(), static_cast<std::size_t>(w) * 3u, w, h, o.data, o.stride_bytes);
    }
    o.width = static_cast<std::uint16_t>(w);
    o.height = static_cast<std::uint16_t>(h);
    o.format = opt_.info.format;
  }
  // Frames lost between two grabs, from the driver's timestamps and the nominal period.
  into.dropped = 0;
  if (opt_.info.fps > 0 && last_ts_us_ != 0 && ts_us > last_ts_us_) {
    const std::uint64_t period_us = static_cast<std::uint64_t>(1e6 / opt_.info.fps);
    const std::uint64_t gap_us = ts_us - last_ts_us_;
    if (period_us > 0 && gap_us > period_us + period_us / 2)
      into.dropped = static_cast<std::uint32_t>((gap_us + period_us / 2) / period_us - 1u);
  }
  last_ts_us_ = ts_us;
  into.timestamp_us = ts_us;
  into.sequence = sequence_;
  sequence_ += 1u + into.dropped;
  return hal::Status::ok;
}

void Dc1394Camera::close() {
  if (cam_) {
    if (capturing_) {
      (void)dc1394_video_set_transmission(cam_, DC1394_OFF);
      (void)dc1394_capture_stop(cam_);
    }
    dc1394_camera_free(cam_);
  }
  cam_ = nullptr;
  capturing_ = false;
  fd_ = -1;
  if (ctx_) dc1394_free(ctx_);
  ctx_ = nullptr;
}

}  // namespace hc::drivers
