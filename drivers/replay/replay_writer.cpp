// drivers/replay/replay_writer.cpp — writes calib.ini, site.conf and left/right PNG frames of a replay directory.
#include "replay/replay_writer.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "imageio/image_io.hpp"

namespace hc::drivers {
namespace {

bool write_text(const std::string& path, const std::string& text, std::string& err);
}  // namespace

// mkdir -p: every missing component of `dir` is created. false with err on failure.
bool make_directories(const std::string& dir, std::string& err) {
  std::string partial;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!partial.empty() && partial != "/") {
        struct stat st {};
        if (::stat(partial.c_str(), &st) != 0) {
          if (::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
            err = partial + ": cannot create directory: " + std::strerror(errno);
            return false;
          }
        } else if (!S_ISDIR(st.st_mode)) {
          err = partial + ": exists and is not a directory";
          return false;
        }
      }
    }
    if (i < dir.size()) partial.push_back(dir[i]);
  }
  return true;
}

namespace {

bool write_text(const std::string& path, const std::string& text, std::string& err) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    err = path + ": cannot create: " + std::strerror(errno);
    return false;
  }
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    err = path + ": write failed";
    return false;
  }
  return true;
}

bool write_side(const std::string& path, const hal::ImageBuffer& img, std::string& err) {
  const int channels = static_cast<int>(hal::bytes_per_pixel(img.format));
  const std::size_t need = static_cast<std::size_t>(img.stride_bytes) * (img.height == 0 ? 0u : img.height - 1u) +
                           static_cast<std::size_t>(img.width) * static_cast<std::size_t>(channels);
  if (img.data == nullptr || img.width == 0 || img.height == 0 || need > img.capacity_bytes) {
    err = path + ": frame buffer is empty or smaller than its stated size";
    return false;
  }
  return write_image8(path, img.width, img.height, channels, img.data, img.stride_bytes, err);
}

}  // namespace

std::string replay_frame_name(std::uint32_t index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06u", static_cast<unsigned>(index));
  return buf;
}

bool ReplayWriter::open(const std::string& dir, const hal::CameraInfo& info, std::string& err,
                        const std::string& bayer) {
  dir_ = dir;
  frames_ = 0;
  if (info.width == 0 || info.height == 0 || info.focal_px <= 0 || info.baseline_mm <= 0) {
    err = dir + ": camera geometry incomplete (width, height, focal_px, baseline_mm)";
    return false;
  }
  if (!make_directories(dir + "/left", err) || !make_directories(dir + "/right", err)) return false;
  char text[512];
  std::snprintf(text, sizeof text,
                "# calib.ini — rectified stereo geometry of this replay (docs/replay-format.md)\n"
                "width = %u\nheight = %u\nfocal_px = %.6f\ncx = %.6f\ncy = %.6f\nbaseline_mm = %.6f\nfps = %.6f\n",
                static_cast<unsigned>(info.width), static_cast<unsigned>(info.height), info.focal_px, info.cx_px,
                info.cy_px, info.baseline_mm, info.fps);
  std::string all = text;
  if (!bayer.empty()) all += "bayer = " + bayer + "\n";
  return write_text(dir + "/calib.ini", all, err);
}

bool ReplayWriter::write_frame(const hal::StereoFrame& frame, std::string& err) {
  if (dir_.empty()) {
    err = "replay writer not opened";
    return false;
  }
  const std::string name = replay_frame_name(frames_) + ".png";
  if (!write_side(dir_ + "/left/" + name, frame.left, err)) return false;
  if (!write_side(dir_ + "/right/" + name, frame.right, err)) return false;
  ++frames_;
  return true;
}

bool ReplayWriter::write_site_conf(const std::string& text, std::string& err) {
  if (dir_.empty()) {
    err = "replay writer not opened";
    return false;
  }
  return write_text(dir_ + "/site.conf", text, err);
}

}  // namespace hc::drivers
