// app/commands/cmd_disparity.cpp — `headcount disparity`: stereo-match one pair, full-frame or restricted to masks.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "config/config.hpp"
#include "firmware/disparity_fill.hpp"
#include "firmware/stereo.hpp"
#include "firmware/subpixel.hpp"
#include "imageio/image_io.hpp"
#include "pipeline_config.hpp"

namespace hc::app {
namespace {

// Grey 8-bit copy of an image read by image_io (colour -> BT.601 grey, 16-bit -> top 8 bits).
std::vector<std::uint8_t> to_grey8(const drivers::Image& im) {
  const std::size_t n = static_cast<std::size_t>(im.width) * im.height;
  std::vector<std::uint8_t> src(n * im.channels);
  if (im.bits == 16)
    for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<std::uint8_t>(im.pixels16[i] >> 8);
  else
    src = im.pixels8;
  std::vector<std::uint8_t> g(n);
  fw::to_gray({src.data(), im.width, im.height, im.width * im.channels, im.channels}, {g.data(), im.width, im.height, im.width, 1});
  return g;
}

}  // namespace

int cmd_disparity(int argc, char** argv) {
  Args args(argc, argv, 1,
            {{"--left", true, false}, {"--right", true, false}, {"--mask-left", true, false},
             {"--mask-right", true, false}, {"--max-disp", true, false}, {"--out", true, false},
             {"--config", true, false}, {"--set", true, true}});
  if (args.help()) {
    std::puts(
        "usage: headcount disparity --left L --right R [--mask-left ML --mask-right MR] --max-disp N --out D.pgm\n"
        "                           [--config FILE] [--set vision.stereo.KEY=VALUE ...]\n\n"
        "Matches a rectified pair (PNG or PGM/PPM, grey or colour) with the firmware's sparse-census matcher.\n"
        "With masks (255 = foreground) only foreground left pixels are matched, against foreground right\n"
        "pixels (subtraction stereo); without, full-frame, followed by the full-frame fill post-pass\n"
        "(vision.fullframe.*: median, speckles removed, short gaps given the farther neighbour; off with\n"
        "--set vision.fullframe.fill=false). Writes a 16-bit PGM of disparity x 16, 0 = none.");
    return 0;
  }
  if (!args.ok()) return usage_error("disparity", args.error());
  if (!args.has("--left") || !args.has("--right") || !args.has("--out") || !args.has("--max-disp"))
    return usage_error("disparity", "--left, --right, --max-disp and --out are required");
  if (args.has("--mask-left") != args.has("--mask-right"))
    return usage_error("disparity", "give both --mask-left and --mask-right, or neither");
  Config cfg;
  std::string err;
  if (args.has("--config") && !cfg.load_file(args.get("--config"), err)) return usage_error("disparity", err);
  for (const auto& s : args.all("--set"))
    if (!cfg.set_assignment(s, "--set", err)) return usage_error("disparity", err);
  fw::PipelineConfig pc;
  {
    const std::string v = args.get("--max-disp");
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n < 1 || n > hc::cap::kMaxDisparity)
      return usage_error("disparity", "--max-disp needs an integer 1.." + std::to_string(hc::cap::kMaxDisparity));
    pc.max_disparity = static_cast<int>(n);
  }
  if (!apply_vision_keys(cfg, pc, err)) return usage_error("disparity", err);

  drivers::Image l, r;
  if (!drivers::read_image(args.get("--left"), l, err) || !drivers::read_image(args.get("--right"), r, err)) {
    std::fprintf(stderr, "headcount disparity: %s\n", err.c_str());
    return 1;
  }
  if (l.width != r.width || l.height != r.height) {
    std::fprintf(stderr, "headcount disparity: left %dx%d and right %dx%d differ in size\n", l.width, l.height, r.width,
                 r.height);
    return 1;
  }
  const int w = l.width, h = l.height;
  std::vector<std::uint8_t> gl = to_grey8(l), gr = to_grey8(r), ml, mr;
  if (args.has("--mask-left")) {
    drivers::Image a, b;
    if (!drivers::read_image(args.get("--mask-left"), a, err) || !drivers::read_image(args.get("--mask-right"), b, err)) {
      std::fprintf(stderr, "headcount disparity: %s\n", err.c_str());
      return 1;
    }
    if (a.width != w || a.height != h || b.width != w || b.height != h) {
      std::fprintf(stderr, "headcount disparity: masks must be %dx%d like the images\n", w, h);
      return 1;
    }
    ml = to_grey8(a);
    mr = to_grey8(b);
  }
  fw::StereoMatcher m;
  if (!m.init(w, h, pc.stereo)) {
    std::fprintf(stderr,
                 "headcount disparity: matcher refused %dx%d with --max-disp %d (this board's capacity: %dx%d, %d "
                 "disparities; block radius <= 7)\n",
                 w, h, pc.stereo.max_disparity, hc::cap::kMaxWidth, hc::cap::kMaxHeight, hc::cap::kMaxDisparity);
    return 1;
  }
  std::vector<std::uint16_t> d(static_cast<std::size_t>(w) * h);
  fw::ImageView<const std::uint8_t> vml, vmr;
  if (!ml.empty()) {
    vml = {ml.data(), w, h, w, 1};
    vmr = {mr.data(), w, h, w, 1};
  }
  m.compute({gl.data(), w, h, w, 1}, {gr.data(), w, h, w, 1}, vml, vmr, {d.data(), w, h, w, 1});
  fw::refine_subpixel({gl.data(), w, h, w, 1}, {gr.data(), w, h, w, 1}, {d.data(), w, h, w, 1}, pc.subpixel);
  fw::DisparityFillParams fp;
  if (ml.empty() && fullframe_fill_keys(cfg, fp)) {  // full-frame only: speckles out, occlusion gaps get the far side
    fp.matcher_radius = pc.stereo.block_radius;
    fp.matcher_max_disparity = pc.stereo.max_disparity;
    fw::DisparityFill fill;
    if (!fill.init(w, h, fp)) {
      std::fprintf(stderr, "headcount disparity: fill post-pass refused %dx%d\n", w, h);
      return 1;
    }
    const fw::DisparityFill::Counts c = fill.apply({d.data(), w, h, w, 1});
    std::fprintf(stderr,
                 "headcount disparity: full-frame fill: %u truncated-search winners and %u speckle pixels removed, "
                 "median changed %u, %u filled\n",
                 c.truncated_px, c.speckle_px, c.median_px, c.filled_px);
  }
  if (!drivers::write_pgm16(args.get("--out"), w, h, d.data(), static_cast<std::size_t>(w), err)) {
    std::fprintf(stderr, "headcount disparity: %s\n", err.c_str());
    return 1;
  }
  std::size_t valid = 0;
  for (auto v : d) valid += v != 0;
  std::fprintf(stderr, "headcount disparity: %dx%d, %zu pixels with a disparity (%.1f%%)\n", w, h, valid,
               100.0 * static_cast<double>(valid) / (static_cast<double>(w) * h));
  return 0;
}

}  // namespace hc::app
