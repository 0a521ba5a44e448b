// app/commands/cmd_eval.cpp — `headcount eval DIR`: runs the pipeline on a replay and scores it against DIR/truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands/commands.hpp"
#include "commands/eval_view.hpp"
#include "commands/miss_breakdown.hpp"
#include "commands/mot_match.hpp"
#include "commands/oracle_candidates.hpp"
#include "commands/replay_run.hpp"
#include "firmware/assignment.hpp"
#include "replay/replay_truth.hpp"

namespace hc::app {

static const char kEvalHelp[] =
    "usage: headcount eval DIR [--config FILE] [--set key=value ...] [--board DIR] [--json OUT]\n"
    "                          [--every N] [--match-mm MM] [--from FRAME] [--max-range-mm MM]\n"
    "                          [--oracle SIGMA_D_PX[,SIGMA_UV_PX]]\n"
    "\n"
    "Runs the whole pipeline on the replay directory DIR itself (the same configuration layers as\n"
    "`headcount replay`) and compares it with DIR/truth (docs/replay-format.md). Prints:\n"
    "  count accuracy per line and direction  1 - |counted - true| / true (1 when both are 0), over the\n"
    "                                         countable crossings: made at or after the scored start by a\n"
    "                                         person whose centre of gravity was in the image for the\n"
    "                                         track's birth hits before it (all crossings are listed too)\n"
    "  MOTA, IDF1, ID switches                reported tracks (confirmed, measured within the last\n"
    "                                         vision.track.report_misses frames) vs visible truth people, matched per\n"
    "                                         frame by 3D distance <= --match-mm (default 500) as CLEAR\n"
    "                                         MOT does: a pair made before is kept while within reach,\n"
    "                                         the rest by minimum total distance\n"
    "  why the misses and false positives     each miss: hidden (under 15 % of its box shows it, from\n"
    "                                         truth/ids), no detection (no candidate within 2x --match-mm),\n"
    "                                         candidate off (within 2x), in a neighbour's track, own track\n"
    "                                         off (an unmatched track within 2x), no track; the first two\n"
    "                                         also counted apart under 2 px of disparity; each false\n"
    "                                         positive: offset, duplicate, ghost (docs/accuracy.md)\n"
    "  3D position error by distance band     matched pairs, by the true distance z (1 m bands): mean\n"
    "                                         distance, mean signed track - truth per camera axis, and\n"
    "                                         the error of people wholly in view (box clear of the border\n"
    "                                         and of the left strip u < d + r the right camera cannot see)\n"
    "  shadow F-measure                       left labels vs truth/shadow (CDnet 0/50/255)\n"
    "  disparity error                        vs truth/disparity where both have a disparity\n"
    "Scoring starts at --from FRAME (default: the first frame after the background has learned, as\n"
    "CDnet's temporal ROI). Truth people whose centre of gravity is outside the image, or frames before\n"
    "the start, are don't-care: neither a miss nor, when a track matches them, a false positive.\n"
    "--max-range-mm MM scores MOTA, IDF1 and ID switches within a rated range only: truth people\n"
    "farther than MM (z) are don't-care, and so are tracks farther than MM that match nobody. Count\n"
    "accuracy is not affected (every crossing in view is judged).\n"
    "--oracle SIGMA_D_PX[,SIGMA_UV_PX] scores the tracker and counter alone: the vision front end's\n"
    "candidates are replaced by the truth people (every one whose centre of gravity is in the image\n"
    "and under whom at least 15 % of their box shows them, from truth/ids), at their true (u, v) and\n"
    "disparity b f / z, plus Gaussian noise of SIGMA_D_PX px in disparity and SIGMA_UV_PX px in u and\n"
    "v (repeatable). The shadow and disparity figures are then not measured.\n"
    "Images are compared every --every N frames (default 5) after the background has learned.\n"
    "  --json OUT   the same figures, machine-readable\n"
    "\n"
    "Exit status: 0 scored, 1 on a read/config error, 2 on a usage error.\n";

namespace {

struct Hyp {
  std::uint32_t id;
  double x, y, z;
};

constexpr int kMaxIdRows = 512, kMaxIdCols = 1024;

struct Band {
  long n = 0;
  double sum_err = 0, sum_z = 0;
  double sum_d[3] = {};  // signed track - truth, camera x / y / z: a bias shows here, noise averages out
  long n_whole = 0;      // pairs whose person is wholly in view (visible box clear of the image border and
                         // of the left strip the right camera cannot see, u < d + r)
  double sum_err_whole = 0, sum_z_whole = 0;
};

double acc(long truth, long got) {
  if (truth == 0) return got == 0 ? 1.0 : 0.0;
  return std::max(0.0, 1.0 - std::fabs(static_cast<double>(got - truth)) / static_cast<double>(truth));
}

}  // namespace

int cmd_eval(int argc, char** argv) {
  Args args(argc, argv, 1,
            {{"--config", true, false}, {"--set", true, true}, {"--board", true, false}, {"--json", true, false},
             {"--every", true, false}, {"--match-mm", true, false}, {"--from", true, false}, {"--max-range-mm", true, false},
             {"--oracle", true, false}});
  if (args.help()) {
    std::fputs(kEvalHelp, stdout);
    return 0;
  }
  if (!args.ok()) return usage_error("eval", args.error());
  if (args.positional().size() != 1) return usage_error("eval", "exactly one replay directory DIR is required");
  ReplayOptions o;
  o.dir = args.positional()[0];
  o.board_dir = args.get("--board", o.board_dir);
  o.config_file = args.get("--config");
  o.sets = args.all("--set");
  const int every = std::max(1, std::atoi(args.get("--every", "5").c_str()));
  const double match_mm = std::atof(args.get("--match-mm", "500").c_str());
  if (match_mm <= 0) return usage_error("eval", "--match-mm must be positive");
  const double max_range_mm = std::atof(args.get("--max-range-mm", "0").c_str());
  if (max_range_mm < 0) return usage_error("eval", "--max-range-mm must be >= 0");
  const long from_arg = args.has("--from") ? std::atol(args.get("--from").c_str()) : -1;
  if (args.has("--from") && from_arg < 0) return usage_error("eval", "--from must be a frame number >= 0");

  OracleParams oracle;
  const bool use_oracle = args.has("--oracle");
  if (use_oracle && !parse_oracle_arg(args.get("--oracle"), oracle))
    return usage_error("eval", "--oracle takes SIGMA_D_PX[,SIGMA_UV_PX], each a number >= 0");

  std::string err;
  std::vector<drivers::TruthTrack> truth_tracks;
  std::vector<drivers::TruthEvent> truth_events;
  if (!drivers::read_truth_tracks(o.dir, truth_tracks, err) || !drivers::read_truth_events(o.dir, truth_events, err)) {
    std::fprintf(stderr, "headcount eval: %s\n", err.c_str());
    return 1;
  }
  std::vector<drivers::TruthZone> truth_zones;
  std::string zerr;
  const bool have_zones = drivers::read_truth_zones(o.dir, truth_zones, zerr);
  std::map<std::uint32_t, std::vector<const drivers::TruthTrack*>> truth_by_frame;
  for (const auto& t : truth_tracks)
    if (t.bbox_w > 0 && t.bbox_h > 0) truth_by_frame[t.frame].push_back(&t);

  if (use_oracle && !use_oracle_candidates(o, oracle, err)) {
    std::fprintf(stderr, "headcount eval: %s\n", err.c_str());
    return 1;
  }

  // Per-frame state.
  std::map<std::uint32_t, std::vector<Hyp>> hyp_by_frame;
  std::map<std::uint32_t, std::vector<MotPoint>> cand_by_frame;  // the pipeline's measurements
  std::map<std::pair<std::string, bool>, long> counted;
  std::map<std::pair<std::uint32_t, std::string>, int> our_zone;  // (frame, zone) -> occupancy
  long shadow_tp = 0, shadow_fp = 0, shadow_fn = 0, fg_tp = 0, fg_fp = 0, fg_fn = 0, shadow_as_fg = 0, shadow_px = 0;
  long disp_n = 0, disp_bad1 = 0, disp_truth_fg = 0, disp_covered = 0, images_compared = 0;
  double disp_abs = 0;
  std::vector<std::uint16_t> tdisp;
  std::vector<std::uint8_t> tshadow;
  fw::PipelineConfig pcfg;
  long ready_frame = -1;  // first frame after the background has learned
  const long frames = run_replay(
      o,
      [&](std::uint32_t frame, const fw::PipelineOutput& out, const fw::Pipeline& pipe) {
        if (ready_frame < 0 && !out.background_learning) ready_frame = frame;
        auto& hv = hyp_by_frame[frame];
        for (int i = 0; i < out.n_tracks; ++i) {
          const fw::TrackReport& t = out.tracks[i];
          if (t.reported) hv.push_back({t.id, double(t.pos.x_mm), double(t.pos.y_mm), double(t.pos.z_mm)});
        }
        const fw::Measurement* ms = nullptr;
        const int nm = pipe.measurements(&ms);
        auto& cv = cand_by_frame[frame];
        for (int i = 0; i < nm; ++i) cv.push_back({i, double(ms[i].x_mm), double(ms[i].y_mm), double(ms[i].z_mm)});
        for (int i = 0; i < out.n_events; ++i)
          ++counted[{pipe.config().lines[out.events[i].line].name, out.events[i].direction == fw::Direction::in}];
        for (int z = 0; z < out.n_zones; ++z) our_zone[{frame, pipe.config().zones[z].name}] = out.zone_occupancy[z];
        if (out.background_learning || use_oracle || frame % every != 0) return true;
        int w = 0, h = 0;
        std::string e;
        const fw::ImageView<const std::uint8_t> lab = pipe.labels_left();
        const fw::ImageView<const std::uint16_t> dq = pipe.disparity_q4();
        bool any = false;
        if (drivers::read_truth_shadow(o.dir, frame, w, h, tshadow, e) && w == lab.width && h == lab.height) {
          any = true;
          for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
              const std::uint8_t t = tshadow[static_cast<std::size_t>(y) * w + x], g = lab.at(x, y);
              shadow_tp += t == 50 && g == 50;
              shadow_fp += t != 50 && g == 50;
              shadow_fn += t == 50 && g != 50;
              shadow_px += t == 50;
              shadow_as_fg += t == 50 && g == 255;
              fg_tp += t == 255 && g == 255;
              fg_fp += t != 255 && g == 255;
              fg_fn += t == 255 && g != 255;
            }
        }
        if (drivers::read_truth_disparity(o.dir, frame, w, h, tdisp, e) && w == dq.width && h == dq.height) {
          any = true;
          for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
              const int t = tdisp[static_cast<std::size_t>(y) * w + x], g = dq.at(x, y);
              const bool fg = tshadow.size() == static_cast<std::size_t>(w) * h
                                  ? tshadow[static_cast<std::size_t>(y) * w + x] == 255
                                  : t > 0;
              if (fg && t > 0) {
                ++disp_truth_fg;
                disp_covered += g > 0;
              }
              if (t == 0 || g == 0) continue;
              const double err_px = std::fabs(g - t) / 16.0;
              ++disp_n;
              disp_abs += err_px;
              disp_bad1 += err_px > 1.0;
            }
        }
        images_compared += any;
        return true;
      },
      pcfg, err,
      [&](const fw::PipelineOutput& out, const fw::Pipeline& pipe) {  // crossings still pending at the end
        for (int i = 0; i < out.n_events; ++i)
          ++counted[{pipe.config().lines[out.events[i].line].name, out.events[i].direction == fw::Direction::in}];
      });
  if (frames < 0) {
    std::fprintf(stderr, "headcount eval: %s\n", err.c_str());
    return 1;
  }

  // Scored window and don't-care truth: before the start, or the centre of gravity outside the image.
  const long start = from_arg >= 0 ? from_arg : std::max(0L, ready_frame);
  const auto in_view = [&](const drivers::TruthTrack& t) {
    return static_cast<long>(t.frame) >= start && t.u >= 0 && t.v >= 0 && t.u < pcfg.width && t.v < pcfg.height;
  };
  // --max-range-mm: tracking scored only within a rated range (truth beyond it is don't-care, and so
  // are tracks beyond it that match nobody). Counts are always judged on every crossing in view.
  const auto cares = [&](const drivers::TruthTrack& t) { return in_view(t) && (max_range_mm <= 0 || t.z_mm <= max_range_mm); };
  std::map<std::int32_t, std::vector<std::uint32_t>> care_frames;  // person -> frames it is in view
  for (const auto& t : truth_tracks)
    if (t.bbox_w > 0 && t.bbox_h > 0 && in_view(t)) care_frames[t.id].push_back(t.frame);
  const auto countable = [&](const drivers::TruthEvent& e) {
    if (static_cast<long>(e.frame) < start || static_cast<long>(e.frame) >= frames) return false;
    const auto it = care_frames.find(e.id);
    if (it == care_frames.end()) return false;
    long before = 0;
    bool at = false;
    for (const std::uint32_t f : it->second) {
      before += f < e.frame;
      at = at || (f + 2 >= e.frame && f <= e.frame + 2);
    }
    return at && before > pcfg.track.birth_hits;
  };

  // MOTA (per-frame optimal matching by 3D distance), ID switches, position error bands.
  MotMatcher matcher(match_mm);
  long gt = 0, fp = 0, fn = 0, hyp_dets = 0, matches = 0;
  std::map<std::pair<std::int32_t, std::uint32_t>, long> pair_frames;  // IDF1 co-occurrence within match_mm
  std::map<int, Band> bands;
  long truncated = 0;
  std::vector<MotPoint> tp, hp;
  MissBreakdown why;
  std::vector<std::uint16_t> tids;
  std::vector<double> visible;
  std::vector<unsigned char> hyp_scored;
  const bool have_ids = std::filesystem::is_directory(o.dir + "/truth/ids");
  for (long f = 0; f < frames; ++f) {
    const auto ti = truth_by_frame.find(static_cast<std::uint32_t>(f));
    static const std::vector<const drivers::TruthTrack*> kNone;
    const auto& tv = ti == truth_by_frame.end() ? kNone : ti->second;
    const auto& hv = hyp_by_frame[static_cast<std::uint32_t>(f)];
    int n = static_cast<int>(tv.size()), m = static_cast<int>(hv.size());
    tp.clear();
    hp.clear();
    bool care_b[MotMatcher::kMaxRows];  // the matcher keeps at most this many people per frame
    for (const auto* t : tv) {
      if (tp.size() < static_cast<std::size_t>(MotMatcher::kMaxRows)) care_b[tp.size()] = cares(*t);
      tp.push_back({t->id, t->x_mm, t->y_mm, t->z_mm});
    }
    for (const auto& h : hv) hp.push_back({h.id, h.x, h.y, h.z});
    int r2c[MotMatcher::kMaxRows];
    if (!matcher.match(tp.data(), care_b, n, hp.data(), m, r2c)) ++truncated;
    int n_care = 0;
    for (int i = 0; i < n; ++i) n_care += care_b[i];
    gt += n_care;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j)
        if (care_b[i] && std::hypot(tv[i]->x_mm - hv[j].x, tv[i]->y_mm - hv[j].y, tv[i]->z_mm - hv[j].z) <= match_mm)
          ++pair_frames[{tv[i]->id, hv[j].id}];
    int matched = 0, matched_dont_care = 0;
    std::vector<bool> hyp_matched(static_cast<std::size_t>(m), false);
    for (int i = 0; i < n; ++i) {
      const int j = r2c[i];
      if (j < 0 || j >= m) continue;
      hyp_matched[static_cast<std::size_t>(j)] = true;
      if (!cares(*tv[i])) {  // a track on a don't-care person: neither hit nor false positive
        ++matched_dont_care;
        continue;
      }
      ++matched;
      const double err3 = std::hypot(tv[i]->x_mm - hv[j].x, tv[i]->y_mm - hv[j].y, tv[i]->z_mm - hv[j].z);
      Band& b = bands[static_cast<int>(std::lround(tv[i]->z_mm / 1000.0))];
      ++b.n;
      b.sum_err += err3;
      b.sum_z += tv[i]->z_mm;
      const drivers::TruthTrack& tt = *tv[i];
      if (wholly_in_stereo_view(tt.bbox_x, tt.bbox_y, tt.bbox_w, tt.bbox_h, tt.z_mm, pcfg.width, pcfg.height,
                                pcfg.baseline_mm, pcfg.focal_px, pcfg.stereo.block_radius)) {
        ++b.n_whole;
        b.sum_err_whole += err3;
        b.sum_z_whole += tt.z_mm;
      }
      b.sum_d[0] += hv[j].x - tv[i]->x_mm;
      b.sum_d[1] += hv[j].y - tv[i]->y_mm;
      b.sum_d[2] += hv[j].z - tv[i]->z_mm;
    }
    if (f < start) continue;  // before the scored window nothing counts, not even false positives
    int beyond = 0;  // unmatched tracks beyond the rated range: not scored
    for (int j = 0; j < m && max_range_mm > 0; ++j) beyond += !hyp_matched[static_cast<std::size_t>(j)] && hv[j].z > max_range_mm;
    // Why the misses and false positives happened (visibility from truth/ids where it exists).
    hyp_scored.assign(static_cast<std::size_t>(m), 0);
    for (int j = 0; j < m; ++j) hyp_scored[static_cast<std::size_t>(j)] = !(max_range_mm > 0 && hv[j].z > max_range_mm);
    visible.assign(static_cast<std::size_t>(n), -1.0);
    bool any_miss = false;
    for (int i = 0; i < n; ++i) any_miss = any_miss || (care_b[i] && (r2c[i] < 0 || r2c[i] >= m));
    int iw = 0, ih = 0;
    std::string ie;
    if (any_miss && have_ids && drivers::read_truth_ids(o.dir, static_cast<std::uint32_t>(f), iw, ih, tids, ie) &&
        iw == pcfg.width && ih == pcfg.height)
      for (int i = 0; i < n; ++i) {
        const drivers::TruthTrack& tt = *tv[i];
        long shown = 0;
        for (int y = std::max(0, tt.bbox_y); y < std::min(ih, tt.bbox_y + tt.bbox_h); ++y)
          for (int x = std::max(0, tt.bbox_x); x < std::min(iw, tt.bbox_x + tt.bbox_w); ++x)
            shown += tids[static_cast<std::size_t>(y) * iw + x] == static_cast<std::uint16_t>(tt.id);
        visible[static_cast<std::size_t>(i)] = static_cast<double>(shown) / (static_cast<double>(tt.bbox_w) * tt.bbox_h);
      }
    static const std::vector<MotPoint> kNoCand;
    const auto ci = cand_by_frame.find(static_cast<std::uint32_t>(f));
    BreakdownInputs bi;
    bi.truth = tp.data();
    bi.care = care_b;
    bi.row_to_hyp = r2c;
    bi.visible_share = visible.data();
    bi.n = n;
    bi.hyp = hp.data();
    bi.hyp_scored = hyp_scored.data();
    bi.m = m;
    bi.candidates = ci == cand_by_frame.end() ? &kNoCand : &ci->second;
    bi.match_mm = match_mm;
    bi.far_z_mm = pcfg.baseline_mm * pcfg.focal_px / 2.0;
    add_frame_breakdown(bi, why);
    matches += matched;
    hyp_dets += m - matched_dont_care - beyond;
    fn += n_care - matched;
    fp += m - matched - matched_dont_care - beyond;
  }
  const long idsw = matcher.id_switches();
  const double mota = gt > 0 ? 1.0 - static_cast<double>(fn + fp + idsw) / static_cast<double>(gt) : 0.0;
  std::map<std::int32_t, int> gt_ids;
  for (const auto& [f, tv] : truth_by_frame)
    if (static_cast<long>(f) < frames)
      for (const auto* t : tv)
        if (cares(*t)) gt_ids.emplace(t->id, 0);
  // IDF1: one-to-one truth id <-> track id maximising frames matched together.
  std::map<std::uint32_t, int> hyp_ids;
  for (const auto& [k, c] : pair_frames) hyp_ids.emplace(k.second, 0);
  int gi = 0, hi = 0;
  for (auto& [id, idx] : gt_ids) idx = gi++;
  for (auto& [id, idx] : hyp_ids) idx = hi++;
  long idtp = 0;
  if (gi > 0 && gi <= kMaxIdRows && gi + hi <= kMaxIdCols) {
    auto ida = std::make_unique<fw::Assignment<kMaxIdRows, kMaxIdCols>>();
    std::vector<std::int64_t> c(static_cast<std::size_t>(kMaxIdRows) * kMaxIdCols, 0);
    for (const auto& [k, cnt] : pair_frames) c[static_cast<std::size_t>(gt_ids[k.first]) * kMaxIdCols + hyp_ids[k.second]] = -cnt;
    std::vector<int> r2c(kMaxIdRows);
    if (ida->solve(c.data(), gi, gi + hi, r2c.data()))
      for (int i = 0; i < gi; ++i)
        if (r2c[i] >= 0 && r2c[i] < hi) idtp -= c[static_cast<std::size_t>(i) * kMaxIdCols + r2c[i]];
  } else if (gi > 0) {
    std::fprintf(stderr, "headcount eval: too many identities for IDF1 (%d truth, %d tracks)\n", gi, hi);
  }
  const double idf1 = gt + hyp_dets > 0 ? 2.0 * idtp / static_cast<double>(gt + hyp_dets) : 0.0;
  const double idsw_per_100 = gt_ids.empty() ? 0.0 : 100.0 * idsw / static_cast<double>(gt_ids.size());

  // Counts per line and direction.
  std::map<std::pair<std::string, bool>, long> truth_count, truth_all;
  for (const auto& e : truth_events) {
    if (static_cast<long>(e.frame) < frames) ++truth_all[{e.line, e.in}];
    if (countable(e)) ++truth_count[{e.line, e.in}];
  }
  std::vector<std::string> line_names;
  for (int i = 0; i < pcfg.n_lines; ++i) line_names.emplace_back(pcfg.lines[i].name);
  for (const auto& [k, c] : truth_count)
    if (std::find(line_names.begin(), line_names.end(), k.first) == line_names.end()) line_names.push_back(k.first);
  // Zones: mean |occupancy - truth| over frames with truth.
  std::map<std::string, std::pair<double, long>> zone_err;
  if (have_zones)
    for (const auto& z : truth_zones) {
      if (static_cast<long>(z.frame) >= frames) continue;
      const auto it = our_zone.find({z.frame, z.zone});
      auto& ze = zone_err[z.zone];
      ze.first += std::fabs((it == our_zone.end() ? 0 : it->second) - z.occupancy);
      ++ze.second;
    }
  const double shadow_f = shadow_tp > 0 ? 2.0 * shadow_tp / static_cast<double>(2 * shadow_tp + shadow_fp + shadow_fn) : 0.0;
  const double fg_f = fg_tp > 0 ? 2.0 * fg_tp / static_cast<double>(2 * fg_tp + fg_fp + fg_fn) : 0.0;
  const double shadow_as_fg_pct = shadow_px > 0 ? 100.0 * shadow_as_fg / static_cast<double>(shadow_px) : 0.0;
  const double disp_mae = disp_n > 0 ? disp_abs / static_cast<double>(disp_n) : 0.0;
  const double disp_bad1_pct = disp_n > 0 ? 100.0 * disp_bad1 / static_cast<double>(disp_n) : 0.0;
  const double disp_cov_pct = disp_truth_fg > 0 ? 100.0 * disp_covered / static_cast<double>(disp_truth_fg) : 0.0;

  std::printf("eval %s: %ld frames, scored from frame %ld, %zu truth people, %ld images compared\n", o.dir.c_str(),
              frames, start, gt_ids.size(), images_compared);
  std::printf("%-24s %-4s %6s %9s %6s %8s\n", "line", "dir", "truth", "countable", "count", "accuracy");
  double min_acc = 1.0;
  for (const auto& name : line_names)
    for (bool in : {true, false}) {
      const long t = truth_count[{name, in}], c = counted[{name, in}];
      min_acc = std::min(min_acc, acc(t, c));
      std::printf("%-24s %-4s %6ld %9ld %6ld %7.1f%%\n", name.c_str(), in ? "in" : "out", truth_all[{name, in}], t, c,
                  100 * acc(t, c));
    }
  std::printf("MOTA %.3f  (gt %ld, fn %ld, fp %ld, idsw %ld)  IDF1 %.3f  ID switches %ld = %.2f per 100 tracks\n",
              mota, gt, fn, fp, idsw, idf1, idsw, idsw_per_100);
  std::printf("misses: hidden %ld, no detection %ld (+ %ld under 2 px of disparity), candidate off %ld (+ %ld), in a"
              " neighbour's track %ld, own track off %ld, no track %ld;  false positives: offset %ld, duplicate %ld,"
              " ghost %ld\n",
              why.hidden, why.no_detection, why.no_detection_far, why.candidate_off, why.candidate_off_far,
              why.neighbours_track, why.track_off, why.no_track, why.fp_offset, why.fp_duplicate, why.fp_ghost);
  std::printf("%-8s %8s %12s %10s %22s %18s\n", "z band", "pairs", "mean err mm", "% of z", "mean dx / dy / dz mm",
              "whole in view: n, %");
  for (const auto& [b, v] : bands) {
    std::printf("%5d m  %8ld %12.1f %9.2f%% %7.0f %7.0f %7.0f", b, v.n, v.sum_err / v.n, 100.0 * v.sum_err / v.sum_z,
                v.sum_d[0] / v.n, v.sum_d[1] / v.n, v.sum_d[2] / v.n);
    if (v.n_whole > 0)
      std::printf(" %10ld %6.2f%%\n", v.n_whole, 100.0 * v.sum_err_whole / v.sum_z_whole);
    else
      std::printf(" %10ld %7s\n", 0L, "-");
  }
  std::printf("shadow F %.3f (shadow px taken as foreground %.2f%%)  foreground F %.3f\n", shadow_f, shadow_as_fg_pct,
              fg_f);
  std::printf("disparity: mean abs error %.3f px, bad-1 %.2f%% of %ld matched px, coverage %.1f%% of true foreground\n",
              disp_mae, disp_bad1_pct, disp_n, disp_cov_pct);
  for (const auto& [z, e] : zone_err) std::printf("zone %-20s mean |occupancy error| %.3f\n", z.c_str(), e.first / e.second);
  if (truncated) std::printf("warning: %ld frames had more people than the matcher holds; extra ignored\n", truncated);

  if (args.has("--json")) {
    std::FILE* f = std::fopen(args.get("--json").c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "headcount eval: cannot write %s\n", args.get("--json").c_str());
      return 1;
    }
    std::fprintf(f, "{\"frames\":%ld,\"scored_from\":%ld,\"truth_people\":%zu,\"lines\":[", frames, start, gt_ids.size());
    bool first = true;
    for (const auto& name : line_names) {
      const long ti = truth_count[{name, true}], ci = counted[{name, true}], to = truth_count[{name, false}],
                 co = counted[{name, false}];
      std::fprintf(f, "%s{\"name\":\"%s\",\"truth_in\":%ld,\"in\":%ld,\"truth_out\":%ld,\"out\":%ld,\"acc_in\":%.4f,\"acc_out\":%.4f,"
                   "\"all_truth_in\":%ld,\"all_truth_out\":%ld}",
                   first ? "" : ",", name.c_str(), ti, ci, to, co, acc(ti, ci), acc(to, co), truth_all[{name, true}],
                   truth_all[{name, false}]);
      first = false;
    }
    std::fprintf(f, "],\"min_count_accuracy\":%.4f,\"mota\":%.4f,\"idf1\":%.4f,\"id_switches\":%ld,"
                 "\"idsw_per_100_tracks\":%.3f,\"gt\":%ld,\"fn\":%ld,\"fp\":%ld,\"pos_err\":[",
                 min_acc, mota, idf1, idsw, idsw_per_100, gt, fn, fp);
    first = true;
    for (const auto& [b, v] : bands) {
      std::fprintf(f, "%s{\"band_m\":%d,\"pairs\":%ld,\"mean_mm\":%.2f,\"pct\":%.3f,\"pairs_whole\":%ld,\"pct_whole\":%.3f}",
                   first ? "" : ",", b, v.n, v.sum_err / v.n, 100.0 * v.sum_err / v.sum_z, v.n_whole,
                   v.n_whole > 0 ? 100.0 * v.sum_err_whole / v.sum_z_whole : -1.0);
      first = false;
    }
    std::fprintf(f, "],\"why\":{\"hidden\":%ld,\"no_detection\":%ld,\"no_detection_far\":%ld,\"candidate_off\":%ld,"
                 "\"candidate_off_far\":%ld,\"neighbours_track\":%ld,\"track_off\":%ld,\"no_track\":%ld,\"fp_offset\":%ld,"
                 "\"fp_duplicate\":%ld,\"fp_ghost\":%ld}",
                 why.hidden, why.no_detection, why.no_detection_far, why.candidate_off, why.candidate_off_far,
                 why.neighbours_track, why.track_off, why.no_track, why.fp_offset, why.fp_duplicate, why.fp_ghost);
    std::fprintf(f, ",\"shadow_f\":%.4f,\"shadow_as_fg_pct\":%.3f,\"foreground_f\":%.4f,\"disparity_mae_px\":%.4f,"
                 "\"disparity_bad1_pct\":%.3f,\"disparity_coverage_pct\":%.2f}\n",
                 shadow_f, shadow_as_fg_pct, fg_f, disp_mae, disp_bad1_pct, disp_cov_pct);
    std::fclose(f);
  }
  return 0;
}

}  // namespace hc::app
