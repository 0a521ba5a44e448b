// app/config/keys_camera.cpp — configuration keys for dc1394, v4l2, rectification, fault recovery.
#include "config/keys.hpp"

namespace hc::app {

static const KeyDesc kCameraKeys[] = {
    {"dc1394.guid", KeyType::string, "", 0, 0, "16",
     "camera GUID, 16 hex digits (/sys/bus/firewire/devices/fw*/guid, or the started: log line); empty = first camera found"},
    {"dc1394.bayer", KeyType::choice, "auto", 0, 0, "auto|RGGB|GRBG|GBRG|BGGR|none",
     "colour filter layout; auto = read from the camera's BAYER_TILE_MAPPING register; none = mono sensor"},
    {"dc1394.format7_mode", KeyType::integer, "3", 0, 7, nullptr,
     "Format7 mode carrying the stereo-interleaved 16-bit image (Bumblebee2: 3)"},
    {"dc1394.coding", KeyType::choice, "raw16", 0, 0, "raw16|mono16",
     "Format7 colour coding: raw16 for colour (Bayer) sensors, mono16 for mono sensors"},
    {"dc1394.dma_buffers", KeyType::integer, "4", 2, 32, nullptr, "libdc1394 DMA ring buffers, set up once at open"},
    {"dc1394.iso_speed", KeyType::choice, "400", 0, 0, "400|800", "isochronous bus speed, Mbit/s (800 = 1394b)"},
    {"v4l2.device", KeyType::string, "/dev/video0", 0, 0, "127",
     "V4L2 node of a side-by-side UVC stereo camera (udev can give it a stable name)"},
    {"v4l2.format", KeyType::choice, "yuyv", 0, 0, "yuyv|grey",
     "pixel format asked of the camera; the frame is (2 x camera.width) x camera.height"},
    {"v4l2.buffers", KeyType::integer, "4", 2, 16, nullptr, "V4L2 mmap buffers, set up once at open"},
    {"v4l2.swap_views", KeyType::boolean, "false", 0, 0, nullptr,
     "true when the left half of the side-by-side frame is the RIGHT camera"},
    {"camera.calibration", KeyType::string, "", 0, 0, "511",
     "OpenCV stereo calibration (K1 D1 K2 D2 R T), one file or intrinsics.yml,extrinsics.yml; set = rectify "
     "every frame and take f/p, u0, v0 and b from it (T in mm)"},
    {"camera.distort_calib", KeyType::string, "", 0, 0, "511",
     "test aid: warp the (rectified) source into raw lens-distorted images of this calibration"},
    {"camera.faults", KeyType::string, "", 0, 0, "511",
     "test aid: injected camera faults KIND:AFTER_FRAMES:LENGTH,... KIND = unplug|stall (LENGTH ms) or garbage "
     "(LENGTH frames)"},
    {"camera.faults_repeat", KeyType::boolean, "false", 0, 0, nullptr, "test aid: repeat camera.faults forever"},
};

std::span<const KeyDesc> camera_keys() { return kCameraKeys; }

}  // namespace hc::app
