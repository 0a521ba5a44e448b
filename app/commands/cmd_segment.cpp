// app/commands/cmd_segment.cpp — `headcount segment`: background + shadow labels (CDnet 0/50/255) of an image sequence.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "config/config.hpp"
#include "firmware/background.hpp"
#include "firmware/shadow.hpp"
#include "imageio/image_io.hpp"
#include "pipeline_config.hpp"

namespace hc::app {

int cmd_segment(int argc, char** argv) {
  Args args(argc, argv, 1, {{"--frames", true, false}, {"--out", true, false}, {"--config", true, false},
                            {"--set", true, true}});
  if (args.help()) {
    std::puts(
        "usage: headcount segment --frames DIR --out DIR [--config FILE] [--set vision.KEY=VALUE ...]\n\n"
        "Runs the background model and the shadow detector over one camera's images (PNG/PGM/PPM in DIR,\n"
        "taken in name order) and writes one PGM per input, same base name, with CDnet labels:\n"
        "0 background, 50 shadow, 255 foreground. The first vision.background.learn_frames are learning\n"
        "(all 0). --config reads vision.* keys from a site file; --set overrides single keys.");
    return 0;
  }
  if (!args.ok()) return usage_error("segment", args.error());
  if (!args.has("--frames") || !args.has("--out")) return usage_error("segment", "--frames and --out are required");
  Config cfg;
  std::string err;
  if (args.has("--config") && !cfg.load_file(args.get("--config"), err)) return usage_error("segment", err);
  for (const auto& s : args.all("--set"))
    if (!cfg.set_assignment(s, "--set", err)) return usage_error("segment", err);
  fw::PipelineConfig pc;
  if (!apply_vision_keys(cfg, pc, err)) return usage_error("segment", err);

  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(args.get("--frames"), ec)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".png" || ext == ".pgm" || ext == ".ppm") files.push_back(e.path());
  }
  if (ec) {
    std::fprintf(stderr, "headcount segment: %s: %s\n", args.get("--frames").c_str(), ec.message().c_str());
    return 1;
  }
  if (files.empty()) {
    std::fprintf(stderr, "headcount segment: no .png/.pgm/.ppm images in %s\n", args.get("--frames").c_str());
    return 1;
  }
  std::sort(files.begin(), files.end());
  const fs::path out_dir = args.get("--out");
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "headcount segment: %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 1;
  }

  fw::BackgroundModel bg;
  fw::ShadowDetector sd;
  int w = 0, h = 0, c = 0;
  std::vector<std::uint8_t> labels;
  std::size_t n_fg = 0, n_shadow = 0;
  for (const auto& f : files) {
    drivers::Image im;
    if (!drivers::read_image(f.string(), im, err)) {
      std::fprintf(stderr, "headcount segment: %s\n", err.c_str());
      return 1;
    }
    if (im.bits != 8) {
      std::fprintf(stderr, "headcount segment: %s: 16-bit images are not supported\n", f.c_str());
      return 1;
    }
    if (w == 0) {
      w = im.width;
      h = im.height;
      c = im.channels;
      if (!bg.init(w, h, c, pc.background) || !sd.init(w, h, c, pc.shadow)) {
        std::fprintf(stderr, "headcount segment: %dx%d x%d refused (this board's capacity is %dx%d) or bad vision.* keys\n",
                     w, h, c, hc::cap::kMaxWidth, hc::cap::kMaxHeight);
        return 1;
      }
      labels.assign(static_cast<std::size_t>(w) * h, 0);
    } else if (im.width != w || im.height != h || im.channels != c) {
      std::fprintf(stderr, "headcount segment: %s is %dx%d x%d, the sequence started %dx%d x%d\n", f.c_str(), im.width,
                   im.height, im.channels, w, h, c);
      return 1;
    }
    const fw::ImageView<const std::uint8_t> frame{im.pixels8.data(), w, h, w * c, c};
    const fw::ImageView<std::uint8_t> lab{labels.data(), w, h, w, 1};
    bg.apply(frame, lab);
    sd.apply(frame, bg.background(), lab);
    for (auto v : labels) {
      n_fg += v == fw::kLabelForeground;
      n_shadow += v == fw::kLabelShadow;
    }
    const fs::path out = out_dir / (f.stem().string() + ".pgm");
    if (!drivers::write_image8(out.string(), w, h, 1, labels.data(), static_cast<std::size_t>(w), err)) {
      std::fprintf(stderr, "headcount segment: %s\n", err.c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "headcount segment: %zu frames %dx%d, mean foreground %.2f%%, shadow %.2f%%, %u global changes\n",
               files.size(), w, h, 100.0 * static_cast<double>(n_fg) / (static_cast<double>(files.size()) * w * h),
               100.0 * static_cast<double>(n_shadow) / (static_cast<double>(files.size()) * w * h), bg.global_changes());
  return 0;
}

}  // namespace hc::app
