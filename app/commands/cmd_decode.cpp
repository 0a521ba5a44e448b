// app/commands/cmd_decode.cpp — `headcount decode`: a raw capture dump (frames back to back) -> replay directory.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "decode/decode.hpp"
#include "drivers_factory.hpp"
#include "replay/replay_writer.hpp"

namespace hc::app {

static const char kDecodeHelp[] =
    "usage: headcount decode --format bb2-interleaved16|sbs-yuyv|sbs-grey --width W --height H\n"
    "                        --in RAW --out DIR [--bayer RGGB|GRBG|GBRG|BGGR|none] [--raw]\n"
    "                        [--swap-views] [--board DIR] [--config FILE] [--set key=value ...]\n"
    "\n"
    "Turns a raw capture dump into the replay format (DIR/calib.ini, DIR/left/, DIR/right/), so a\n"
    "capture from the field can be examined and replayed on any machine.\n"
    "\n"
    "  --format F     bb2-interleaved16: W x H 16-bit pixels per frame, byte 0 = RIGHT camera,\n"
    "                 byte 1 = LEFT camera (Bumblebee2 Format7 stereo-interleaved, as libdc1394\n"
    "                 delivers it); sbs-yuyv: (2 W) x H YUYV, left view in the left half;\n"
    "                 sbs-grey: (2 W) x H 8-bit grey, left view in the left half\n"
    "  --width W      width of ONE view, pixels (the output image width)\n"
    "  --height H     height, pixels\n"
    "  --in RAW       the dump: whole frames back to back, no headers, rows without padding\n"
    "  --out DIR      replay directory to create\n"
    "  --bayer P      bb2-interleaved16 only: colour filter layout (default none = mono sensor)\n"
    "  --raw          bb2-interleaved16: keep the Bayer mosaic (grey PNGs, calib.ini `bayer = P`)\n"
    "                 instead of demosaicing to RGB\n"
    "  --swap-views   side-by-side formats: the left half is the RIGHT camera\n"
    "  --board/--config/--set  take calib.ini's geometry (camera.focal_px, cx, cy, baseline_mm,\n"
    "                 fps) from a configuration; otherwise the schema defaults are written\n"
    "\n"
    "A trailing partial frame is reported and ignored.\n"
    "Exit status: 0 done, 1 on an I/O or data error, 2 on a usage error.\n";

int cmd_decode(int argc, char** argv) {
  Args args(argc, argv, 1,
            {{"--format", true, false}, {"--width", true, false}, {"--height", true, false}, {"--in", true, false},
             {"--out", true, false}, {"--bayer", true, false}, {"--raw", false, false}, {"--swap-views", false, false},
             {"--board", true, false}, {"--config", true, false}, {"--set", true, true}});
  if (args.help()) {
    std::fputs(kDecodeHelp, stdout);
    return 0;
  }
  if (!args.ok()) return usage_error("decode", args.error());
  if (!args.positional().empty()) return usage_error("decode", "unexpected argument '" + args.positional()[0] + "'");
  for (const char* need : {"--format", "--width", "--height", "--in", "--out"})
    if (!args.has(need)) return usage_error("decode", std::string(need) + " is required");
  const std::string format = args.get("--format");
  const bool bb2 = format == "bb2-interleaved16", yuyv = format == "sbs-yuyv", grey = format == "sbs-grey";
  if (!bb2 && !yuyv && !grey) return usage_error("decode", "--format must be bb2-interleaved16, sbs-yuyv or sbs-grey");
  char* end = nullptr;
  const std::string width_text = args.get("--width"), height_text = args.get("--height");
  const long w = std::strtol(width_text.c_str(), &end, 10);
  if (*end || w < 2 || w > 4096) return usage_error("decode", "--width must be 2..4096");
  const long h = std::strtol(height_text.c_str(), &end, 10);
  if (*end || h < 2 || h > 4096) return usage_error("decode", "--height must be 2..4096");
  if (yuyv && (w & 1)) return usage_error("decode", "--width must be even for sbs-yuyv");
  drivers::decode::Bayer bayer = drivers::decode::Bayer::none;
  if (args.has("--bayer")) {
    if (!bb2) return usage_error("decode", "--bayer applies to bb2-interleaved16 only");
    if (!drivers::decode::parse_bayer(args.get("--bayer"), bayer))
      return usage_error("decode", "--bayer must be RGGB, GRBG, GBRG, BGGR or none");
  }
  const bool raw = args.has("--raw");
  if (raw && (!bb2 || bayer == drivers::decode::Bayer::none))
    return usage_error("decode", "--raw needs --format bb2-interleaved16 and a --bayer pattern");

  Config cfg;
  std::string err;
  if (args.has("--board") && !load_layered_config(args.get("--board"), args.get("--config"), args.all("--set"), cfg, err)) {
    std::fprintf(stderr, "headcount decode: configuration error: %s\n", err.c_str());
    return 1;
  }
  if (!args.has("--board")) {
    for (const std::string& s : args.all("--set")) {
      if (!cfg.set_assignment(s, "--set", err)) {
        std::fprintf(stderr, "headcount decode: %s\n", err.c_str());
        return 1;
      }
    }
  }
  hal::CameraInfo info = camera_info_from_config(cfg);
  info.width = static_cast<std::uint16_t>(w);
  info.height = static_cast<std::uint16_t>(h);
  const bool colour = bb2 ? bayer != drivers::decode::Bayer::none && !raw : yuyv;
  info.format = colour ? hal::PixelFormat::rgb8 : hal::PixelFormat::gray8;

  const std::size_t W = static_cast<std::size_t>(w), H = static_cast<std::size_t>(h);
  const std::size_t frame_bytes = bb2 ? W * H * 2 : yuyv ? 2 * W * H * 2 : 2 * W * H;
  std::FILE* in = std::fopen(args.get("--in").c_str(), "rb");
  if (!in) {
    std::fprintf(stderr, "headcount decode: %s: cannot open\n", args.get("--in").c_str());
    return 1;
  }
  drivers::ReplayWriter writer;
  if (!writer.open(args.get("--out"), info, err, raw ? drivers::decode::to_string(bayer) : "")) {
    std::fprintf(stderr, "headcount decode: %s\n", err.c_str());
    std::fclose(in);
    return 1;
  }
  const std::size_t bpp = hal::bytes_per_pixel(info.format);
  std::vector<std::uint8_t> buf(frame_bytes), left(W * H * bpp), right(W * H * bpp), pl(W * H), pr(W * H);
  hal::StereoFrame f;
  f.left = {left.data(), static_cast<std::uint32_t>(left.size()), info.width, info.height,
            static_cast<std::uint32_t>(W * bpp), info.format};
  f.right = {right.data(), static_cast<std::uint32_t>(right.size()), info.width, info.height,
             static_cast<std::uint32_t>(W * bpp), info.format};
  const bool swap = args.has("--swap-views");
  int rc = 0;
  for (;;) {
    const std::size_t n = std::fread(buf.data(), 1, frame_bytes, in);
    if (n == 0) break;
    if (n < frame_bytes) {
      std::fprintf(stderr, "headcount decode: %zu trailing bytes (a partial frame of %zu) ignored\n", n, frame_bytes);
      break;
    }
    if (bb2) {
      drivers::decode::deinterleave_bb2(buf.data(), W * 2, info.width, info.height, pl.data(), W, pr.data(), W);
      if (colour) {
        drivers::decode::demosaic_bilinear(pl.data(), W, info.width, info.height, bayer, left.data(), W * 3);
        drivers::decode::demosaic_bilinear(pr.data(), W, info.width, info.height, bayer, right.data(), W * 3);
      } else {
        left.assign(pl.begin(), pl.end());
        right.assign(pr.begin(), pr.end());
      }
    } else if (yuyv) {
      drivers::decode::split_sbs_yuyv(buf.data(), 4 * W, info.width, info.height, info.format, swap, left.data(), W * bpp,
                                      right.data(), W * bpp);
    } else {
      drivers::decode::split_sbs_grey(buf.data(), 2 * W, info.width, info.height, info.format, swap, left.data(), W * bpp,
                                      right.data(), W * bpp);
    }
    f.sequence = writer.frames_written();
    if (!writer.write_frame(f, err)) {
      std::fprintf(stderr, "headcount decode: %s\n", err.c_str());
      rc = 1;
      break;
    }
  }
  if (std::ferror(in)) {
    std::fprintf(stderr, "headcount decode: %s: read error\n", args.get("--in").c_str());
    rc = 1;
  }
  std::fclose(in);
  std::fprintf(stderr, "headcount decode: %u frames (%s %ldx%ld) written to %s\n", writer.frames_written(),
               format.c_str(), w, h, args.get("--out").c_str());
  if (rc == 0 && writer.frames_written() == 0) {
    std::fprintf(stderr, "headcount decode: %s holds no whole frame of %zu bytes\n", args.get("--in").c_str(), frame_bytes);
    rc = 1;
  }
  return rc;
}

}  // namespace hc::app
