// drivers/v4l2/v4l2_camera.cpp — V4L2 mmap streaming and side-by-side split for UVC stereo cameras.
#include "v4l2/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "decode/decode.hpp"

namespace hc::drivers {

namespace {

int xioctl(int fd, unsigned long req, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, req, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

hal::Status from_errno(int e) {
  switch (e) {
    case ENOENT:
    case ENODEV:
    case ENXIO: return hal::Status::no_device;
    case EBUSY: return hal::Status::busy;
    case EINVAL: return hal::Status::not_supported;
    default: return hal::Status::io_error;
  }
}

}  // namespace

hal::Status V4l2Camera::open() {
  close();
  const int w = opt_.info.width, h = opt_.info.height;
  if (w < 2 || h < 1 || (w & 1) || opt_.buffers < 2 || opt_.buffers > kMaxBuffers) return hal::Status::invalid_argument;
  fd_ = ::open(opt_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return from_errno(errno);
  auto fail = [&](hal::Status s) {
    close();
    return s;
  };
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
    // ENOTTY/EINVAL: the node exists but is not a V4L2 device.
    return fail(errno == ENOTTY || errno == EINVAL ? hal::Status::bad_format : from_errno(errno));
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) return fail(hal::Status::not_supported);

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(2 * w);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(h);
  fmt.fmt.pix.pixelformat = opt_.format == V4l2Format::yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &fmt) != 0) return fail(from_errno(errno));
  if (fmt.fmt.pix.width != static_cast<std::uint32_t>(2 * w) || fmt.fmt.pix.height != static_cast<std::uint32_t>(h) ||
      fmt.fmt.pix.pixelformat != (opt_.format == V4l2Format::yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY))
    return fail(hal::Status::bad_format);
  const std::uint32_t min_line = static_cast<std::uint32_t>(2 * w) * (opt_.format == V4l2Format::yuyv ? 2u : 1u);
  bytes_per_line_ = fmt.fmt.pix.bytesperline >= min_line ? fmt.fmt.pix.bytesperline : min_line;

  if (opt_.info.fps > 0) {  // best effort: many UVC cameras offer a fixed set of rates
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(opt_.info.fps * 1000.0 + 0.5);
    (void)xioctl(fd_, VIDIOC_S_PARM, &parm);
  }

  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(opt_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0) return fail(from_errno(errno));
  if (req.count < 2 || req.count > static_cast<std::uint32_t>(kMaxBuffers)) return fail(hal::Status::no_space);
  n_buffers_ = static_cast<int>(req.count);
  for (int i = 0; i < n_buffers_; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = static_cast<std::uint32_t>(i);
    if (xioctl(fd_, VIDIOC_QUERYBUF, &b) != 0) return fail(from_errno(errno));
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (p == MAP_FAILED) return fail(hal::Status::io_error);
    bufs_[static_cast<std::size_t>(i)] = {p, b.length};
    if (xioctl(fd_, VIDIOC_QBUF, &b) != 0) return fail(from_errno(errno));
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) return fail(from_errno(errno));
  streaming_ = true;
  have_sequence_ = false;
  return hal::Status::ok;
}

hal::Status V4l2Camera::grab(hal::StereoFrame& into, std::uint32_t timeout_ms) {
  if (fd_ < 0 || !streaming_) return hal::Status::no_device;
  const int w = opt_.info.width, h = opt_.info.height;
  const std::uint32_t row = static_cast<std::uint32_t>(w) * hal::bytes_per_pixel(opt_.info.format);
  for (hal::ImageBuffer* b : {&into.left, &into.right}) {
    if (!b->data || b->stride_bytes < row || b->capacity_bytes < b->stride_bytes * static_cast<std::uint32_t>(h - 1) + row)
      return hal::Status::no_space;
  }
  pollfd p{fd_, POLLIN, 0};
  const int n = ::poll(&p, 1, static_cast<int>(timeout_ms));
  if (n == 0 || (n < 0 && errno == EINTR)) return hal::Status::timeout;
  if (n < 0) return hal::Status::io_error;
  if (p.revents & (POLLHUP | POLLNVAL)) return hal::Status::no_device;
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
    if (errno == EAGAIN) return hal::Status::timeout;
    return errno == ENODEV || errno == EIO ? hal::Status::no_device : hal::Status::io_error;
  }
  const Mapped& m = bufs_[b.index < static_cast<std::uint32_t>(n_buffers_) ? b.index : 0];
  const std::uint32_t src_row = static_cast<std::uint32_t>(2 * w) * (opt_.format == V4l2Format::yuyv ? 2u : 1u);
  const bool short_frame = b.bytesused < bytes_per_line_ * static_cast<std::uint32_t>(h - 1) + src_row || b.bytesused > m.length;
  if ((b.flags & V4L2_BUF_FLAG_ERROR) || short_frame) {
    ++error_frames_;
    (void)xioctl(fd_, VIDIOC_QBUF, &b);
    return hal::Status::timeout;
  }
  const auto* src = static_cast<const std::uint8_t*>(m.start);
  if (opt_.format == V4l2Format::yuyv) {
    decode::split_sbs_yuyv(src, bytes_per_line_, w, h, opt_.info.format, opt_.swap_views, into.left.data,
                           into.left.stride_bytes, into.right.data, into.right.stride_bytes);
  } else {
    decode::split_sbs_grey(src, bytes_per_line_, w, h, opt_.info.format, opt_.swap_views, into.left.data,
                           into.left.stride_bytes, into.right.data, into.right.stride_bytes);
  }
  into.timestamp_us = static_cast<std::uint64_t>(b.timestamp.tv_sec) * 1000000u + static_cast<std::uint64_t>(b.timestamp.tv_usec);
  into.sequence = b.sequence;
  into.dropped = have_sequence_ && b.sequence > last_sequence_ + 1u ? b.sequence - last_sequence_ - 1u : 0u;
  last_sequence_ = b.sequence;
  have_sequence_ = true;
  for (hal::ImageBuffer* o : {&into.left, &into.right}) {
    o->width = static_cast<std::uint16_t>(w);
    o->height = static_cast<std::uint16_t>(h);
    o->format = opt_.info.format;
  }
  if (xioctl(fd_, VIDIOC_QBUF, &b) != 0) return errno == ENODEV ? hal::Status::no_device : hal::Status::io_error;
  return hal::Status::ok;
}

void V4l2Camera::close() {
  if (fd_ >= 0 && streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  for (int i = 0; i < n_buffers_; ++i) {
    Mapped& m = bufs_[static_cast<std::size_t>(i)];
    if (m.start) ::munmap(m.start, m.length);
    m = {};
  }
  if (fd_ >= 0 && n_buffers_ > 0) {
    v4l2_requestbuffers req{};
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    (void)xioctl(fd_, VIDIOC_REQBUFS, &req);
  }
  n_buffers_ = 0;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace hc::drivers
