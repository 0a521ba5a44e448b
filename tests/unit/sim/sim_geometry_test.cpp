// tests/unit/sim/sim_geometry_test.cpp — the simulator's ground truth checked against geometry, light and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <dirent.h>
#include <map>
#include <string>
#include <vector>

#include "sim/scene.hpp"
#include "sim/sim_camera.hpp"

namespace {

using hc::drivers::sim::Scenario;
using hc::drivers::sim::Scene;

// A 320x240 test scene; `extra` lines override the defaults.
Scenario scenario(const std::string& extra) {
  const std::string text =
      "width = 320\nheight = 240\nfps = 15\nframes = 0\nseed = 5\ninitial_people = 8\narrival_per_min = 30\n"
      "line.ground.from = -1300,9000\nline.ground.to = 5800,9000\n"
      "line.gallery.from = -8800,8000\nline.gallery.to = -1700,8000\nline.gallery.in = right\n"
      "zone.near.rect = -1400,2000,5900,9000\n" +
      extra;
  Scenario sc;
  std::string err;
  EXPECT_TRUE(hc::drivers::sim::parse_scenario(text, "test", sc, err)) << err;
  return sc;
}

hc::hal::CameraInfo info320() {
  hc::hal::CameraInfo i;
  i.width = 320;
  i.height = 240;
  i.format = hc::hal::PixelFormat::rgb8;
  i.focal_px = 256.75;
  i.cx_px = 159.5;
  i.cy_px = 119.5;
  i.baseline_mm = 120;
  i.fps = 15;
  return i;
}

struct Frames {
  std::vector<std::uint8_t> l, r;
  hc::hal::StereoFrame f;
  explicit Frames(const hc::hal::CameraInfo& i) : l(i.width * 3u * i.height), r(l.size()) {
    f.left = hc::hal::ImageBuffer{l.data(), static_cast<std::uint32_t>(l.size()), i.width, i.height, i.width * 3u,
                                  hc::hal::PixelFormat::rgb8};
    f.right = f.left;
    f.right.data = r.data();
  }
};

TEST(SimGeometry, TrueDisparityMatchesDepthAndPersonPixelsLieOnTheirBody) {
  Scene scene;
  std::string err;
  ASSERT_TRUE(scene.init(scenario(""), info320(), 5, err)) << err;
  scene.set_truth(true);
  Frames fr(info320());
  const auto ci = info320();
  int person_px = 0;
  for (int k = 0; k < 5; ++k) {
    if (k > 0) scene.step();
    scene.render(fr.f.left, fr.f.right);
    std::map<int, const hc::drivers::sim::PersonTruth*> by_id;
    for (int t = 0; t < scene.truth_count(); ++t) by_id[scene.truth(t).id] = &scene.truth(t);
    for (std::size_t i = 0; i < 320u * 240u; ++i) {
      const std::uint16_t z = scene.depth_left_mm(i);
      const std::uint16_t q4 = scene.disparity_q4()[i];
      if (z == 0xFFFF) {
        EXPECT_EQ(q4, 0);
        continue;
      }
      // d = b f / (z p), with f/p = focal_px: within 1/16 px.
      const double d_px = ci.baseline_mm * ci.focal_px / z;
      ASSERT_LE(std::fabs(q4 / 16.0 - d_px), 1.0 / 32 + 1e-9) << "pixel " << i;
      const int id = scene.person_ids()[i];
      if (id == 0) continue;
      ASSERT_EQ(scene.labels()[i], 255);
      ++person_px;
      // Reconstruct the pixel in 3D from (u, v, d) and check it is on that person's body:
      // within the body's radius of the CoG axis and between the feet and the head top.
      const auto* t = by_id.at(id);
      const double zz = 16.0 * ci.baseline_mm * ci.focal_px / q4;
      const double u = static_cast<double>(i % 320), v = static_cast<double>(i / 320);
      const double p[3] = {(u - ci.cx_px) * zz / ci.focal_px, (v - ci.cy_px) * zz / ci.focal_px, zz};
      // Vertical axis of the person in the camera frame: from the CoG to the head top.
      double ax[3], q[3];
      for (int c = 0; c < 3; ++c) {
        ax[c] = t->head_mm[c] - t->cog_mm[c];
        q[c] = p[c] - t->cog_mm[c];
      }
      const double axl = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
      const double along = (q[0] * ax[0] + q[1] * ax[1] + q[2] * ax[2]) / axl;
      double perp2 = 0;
      for (int c = 0; c < 3; ++c) {
        const double e = q[c] - along * ax[c] / axl;
        perp2 += e * e;
      }
      const double H = t->height_mm, slack = 0.6 * zz * zz / (16.0 * ci.baseline_mm * ci.focal_px) + 20;  // 1/32 px
      EXPECT_LE(along, axl + slack) << "above the head, id " << id;
      EXPECT_GE(along, -0.55 * H - slack) << "below the feet, id " << id;
      EXPECT_LE(std::sqrt(perp2), 0.25 * H * 1.25 + 60 + slack) << "off the body axis, id " << id;
    }
  }
  EXPECT_GT(person_px, 200) << "the test scene should show people";
}

TEST(SimGeometry, ProjectedCentreOfGravityMatchesItsPositionAndSilhouette) {
  Scene scene;
  std::string err;
  ASSERT_TRUE(scene.init(scenario(""), info320(), 9, err)) << err;
  scene.set_truth(true);
  Frames fr(info320());
  const auto ci = info320();
  int checked = 0;
  for (int k = 0; k < 6; ++k) {
    if (k > 0) scene.step();
    scene.render(fr.f.left, fr.f.right);
    for (int n = 0; n < scene.truth_count(); ++n) {
      const auto& t = scene.truth(n);
      EXPECT_NEAR(t.u, ci.cx_px + ci.focal_px * t.cog_mm[0] / t.cog_mm[2], 1e-6);
      EXPECT_NEAR(t.v, ci.cy_px + ci.focal_px * t.cog_mm[1] / t.cog_mm[2], 1e-6);
      const int u = static_cast<int>(std::lround(t.u)), v = static_cast<int>(std::lround(t.v));
      if (t.visible_px < 60 || u < 2 || v < 2 || u > 317 || v > 237) continue;
      // The CoG is inside the body, so its projection is on the person's own silhouette unless
      // somebody or something stands in front: then the pixel is nearer than the CoG.
      bool own = false, nearer = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t i = static_cast<std::size_t>(v + dy) * 320u + static_cast<std::size_t>(u + dx);
          own = own || scene.person_ids()[i] == t.id;
          nearer = nearer && scene.depth_left_mm(i) < t.cog_mm[2];
        }
      EXPECT_TRUE(own || nearer) << "id " << t.id;
      if (own) {
        EXPECT_GE(u, t.bbox_x);
        EXPECT_LT(u, t.bbox_x + t.bbox_w);
        EXPECT_GE(v, t.bbox_y);
        EXPECT_LT(v, t.bbox_y + t.bbox_h);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(SimGeometry, ShadowPixelsAreDarkerWithBoundedChromaticityShift) {
  // Noise, drift and gain off so that a pixel can be compared with its static colour exactly.
  Scene scene;
  std::string err;
  ASSERT_TRUE(scene.init(scenario("noise = 0\ndrift = 0\nsun_elevation_deg = 35\nshadow_strength = 1\n"), info320(), 3,
                         err))
      << err;
  scene.set_truth(true);
  Frames fr(info320());
  scene.render(fr.f.left, fr.f.right);
  int shadow_px = 0, static_px = 0;
  for (std::size_t i = 0; i < 320u * 240u; ++i) {
    const std::uint8_t lab = scene.labels()[i];
    const std::uint8_t* px = &fr.l[3 * i];
    if (lab == 0) {
      // Not shadowed and not a person: within 1/4 sun cover of the static colour.
      bool same = true;
      for (int c = 0; c < 3; ++c) same = same && px[c] <= scene.static_left(i, c);
      static_px += same ? 1 : 0;
      continue;
    }
    if (lab != 50) continue;
    // A pixel at a person's silhouette integrates person and floor (2x2 sub-samples): mixed, skip.
    const int x = static_cast<int>(i % 320), y = static_cast<int>(i / 320);
    bool at_person = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx >= 0 && yy >= 0 && xx < 320 && yy < 240) at_person = at_person || scene.labels()[yy * 320 + xx] == 255;
      }
    if (at_person) continue;
    ++shadow_px;
    double s = 0, sb = 0, chroma[3], chroma_bg[3];
    for (int c = 0; c < 3; ++c) {
      ASSERT_LE(px[c], scene.static_left(i, c)) << "shadow brighter than background at " << i;
      s += px[c];
      sb += scene.static_left(i, c);
    }
    ASSERT_LT(s, sb) << "shadow not darker at " << i;
    for (int c = 0; c < 3; ++c) {
      chroma[c] = px[c] / (s + 1e-9);
      chroma_bg[c] = scene.static_left(i, c) / sb;
      // Bounded chromaticity shift (the sky-lit shadow is slightly bluer than the sunlit floor).
      EXPECT_LT(std::fabs(chroma[c] - chroma_bg[c]), 0.06) << "pixel " << i << " channel " << c;
    }
  }
  EXPECT_GT(shadow_px, 50) << "the scene should have cast shadows";
  EXPECT_GT(static_px, 320 * 240 / 2);
}

TEST(SimGeometry, RightImageIsTheLeftShiftedByTheTrueDisparity) {
  // Without noise, a left pixel and the right pixel d to its left show the same surface point:
  // colours agree closely, much better than at a wrong disparity.
  Scene scene;
  std::string err;
  ASSERT_TRUE(scene.init(scenario("noise = 0\n"), info320(), 4, err)) << err;
  scene.set_truth(true);
  Frames fr(info320());
  scene.render(fr.f.left, fr.f.right);
  double err_true = 0, err_wrong = 0;
  int n = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 40; u < 320; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * 320u + static_cast<std::size_t>(u);
      const int q4 = scene.disparity_q4()[i];
      if (q4 == 0) continue;
      const int ur = u - (q4 + 8) / 16, uw = u - (q4 + 8) / 16 - 3;
      if (uw < 0) continue;
      for (int c = 0; c < 3; ++c) {
        err_true += std::abs(fr.l[3 * i + c] - fr.r[(static_cast<std::size_t>(v) * 320u + ur) * 3 + c]);
        err_wrong += std::abs(fr.l[3 * i + c] - fr.r[(static_cast<std::size_t>(v) * 320u + uw) * 3 + c]);
      }
      ++n;
    }
  ASSERT_GT(n, 1000);
  EXPECT_LT(err_true / n, 0.5 * err_wrong / n) << "true " << err_true / n << " wrong " << err_wrong / n;
}

TEST(SimDeterminism, SameSeedSameBytesOtherSeedOtherBytes) {
  auto run = [](std::uint64_t seed) {
    Scene scene;
    std::string err;
    EXPECT_TRUE(scene.init(scenario(""), info320(), seed, err)) << err;
    Frames fr(info320());
    std::vector<std::uint8_t> all;
    for (int k = 0; k < 3; ++k) {
      if (k > 0) scene.step();
      scene.render(fr.f.left, fr.f.right);
      all.insert(all.end(), fr.l.begin(), fr.l.end());
      all.insert(all.end(), fr.r.begin(), fr.r.end());
    }
    return all;
  };
  const auto a = run(42), b = run(42), c = run(43);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
}

TEST(SimCamera, GrabsPacedFramesEndsOrLoopsAndRefusesSmallBuffers) {
  struct FakeClock final : hc::hal::Clock {
    std::uint64_t t = 0;
    std::uint64_t now_us() const override { return t; }
    void sleep_us(std::uint64_t d) override { t += d; }
    std::int32_t local_seconds_of_day() const override { return -1; }
  } clock;
  Scenario sc = scenario("");
  sc.frames = 3;
  hc::drivers::sim::SimCamera cam(sc, info320(), 0, false, clock);
  ASSERT_EQ(cam.open(), hc::hal::Status::ok);
  Frames fr(info320());
  for (std::uint32_t k = 0; k < 3; ++k) {
    ASSERT_EQ(cam.grab(fr.f, 1000), hc::hal::Status::ok);
    EXPECT_EQ(fr.f.sequence, k);
  }
  EXPECT_EQ(clock.t, 2u * 66666u);  // paced at 15 fps on the given clock: frame 0 at once, then 1/15 s each
  EXPECT_EQ(cam.grab(fr.f, 1000), hc::hal::Status::end_of_stream);
  hc::drivers::sim::SimCamera looping(sc, info320(), 0, true, clock);
  ASSERT_EQ(looping.open(), hc::hal::Status::ok);
  for (int k = 0; k < 7; ++k) ASSERT_EQ(looping.grab(fr.f, 1000), hc::hal::Status::ok);
  EXPECT_EQ(looping.scene()->frame(), 0u);  // frames 0,1,2,0,1,2,0
  hc::hal::StereoFrame small = fr.f;
  small.left.capacity_bytes -= 1;
  EXPECT_EQ(looping.grab(small, 1000), hc::hal::Status::no_space);
}

TEST(SimCamera, FullSceneDropsAndCountsArrivals) {
  Scene scene;
  std::string err;
  // 2000 arrivals a minute at 15 fps = 2.2 per frame: the 64-person table fills up.
  ASSERT_TRUE(scene.init(scenario("arrival_per_min = 2000\ninitial_people = 64\n"), info320(), 1, err)) << err;
  for (int k = 0; k < 10; ++k) scene.step();
  EXPECT_EQ(scene.active_people(), hc::drivers::sim::kMaxPeople);
  EXPECT_GT(scene.dropped_arrivals(), 0u);
}

TEST(SimScenarios, ShippedScenariosParseAndCoverBothResolutions) {
  const std::string dir = std::string(HC_SOURCE_DIR) + "/board/host-sim/scenarios";
  DIR* d = opendir(dir.c_str());
  ASSERT_NE(d, nullptr) << dir;
  int n = 0, at640 = 0, at320 = 0;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() < 5 || name.substr(name.size() - 4) != ".ini") continue;
    Scenario sc;
    std::string err;
    EXPECT_TRUE(hc::drivers::sim::load_scenario(dir + "/" + name, sc, err)) << err;
    ++n;
    at640 += sc.width == 640 && sc.height == 480;
    at320 += sc.width == 320 && sc.height == 240;
    EXPECT_FALSE(sc.lines.empty()) << name;
  }
  closedir(d);
  EXPECT_GE(n, 8);
  EXPECT_GE(at640, 1);
  EXPECT_GE(at320, 1);
  Scenario sc;
  std::string err;
  EXPECT_TRUE(hc::drivers::sim::parse_scenario(hc::drivers::sim::builtin_scenario_text(), "builtin", sc, err)) << err;
  EXPECT_EQ(sc.frames, 0u);
}

TEST(SimScenarios, BuiltInMatchesEndlessIniAndItsShippedSiteFile) {
  // The board's default (built-in) scene, endless.ini and endless.site.conf must not drift apart.
  Scenario a, b;
  std::string err;
  ASSERT_TRUE(hc::drivers::sim::parse_scenario(hc::drivers::sim::builtin_scenario_text(), "builtin", a, err)) << err;
  const std::string dir = std::string(HC_SOURCE_DIR) + "/board/host-sim/scenarios/";
  ASSERT_TRUE(hc::drivers::sim::load_scenario(dir + "endless.ini", b, err)) << err;
  hc::hal::CameraInfo i = info320();
  Scene sa, sb;
  ASSERT_TRUE(sa.init(a, i, 0, err)) << err;
  ASSERT_TRUE(sb.init(b, i, 0, err)) << err;
  auto body = [](const std::string& t) {  // drop comments and camera.* lines
    std::string out, line;
    for (std::size_t p = 0; p <= t.size(); ++p) {
      if (p == t.size() || t[p] == '\n') {
        if (!line.empty() && line[0] != '#' && line.rfind("camera.", 0) != 0) out += line + "\n";
        line.clear();
      } else {
        line.push_back(t[p]);
      }
    }
    return out;
  };
  EXPECT_EQ(body(sa.site_conf_text()), body(sb.site_conf_text()));
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.arrival_per_min, b.arrival_per_min);
  EXPECT_EQ(a.frames, 0u);
  EXPECT_EQ(b.frames, 0u);
  std::FILE* f = std::fopen((dir + "endless.site.conf").c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::string shipped;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) shipped.append(buf, n);
  std::fclose(f);
  EXPECT_EQ(body(shipped), body(sa.site_conf_text()));
}

TEST(SimScenarios, ErrorsNameTheLine) {
  Scenario sc;
  std::string err;
  EXPECT_FALSE(hc::drivers::sim::parse_scenario("width = 320\nbogus = 1\n", "s.ini", sc, err));
  EXPECT_NE(err.find("s.ini:2"), std::string::npos) << err;
  EXPECT_FALSE(hc::drivers::sim::parse_scenario("speed_mps = 2,1\n", "s.ini", sc, err));
  EXPECT_FALSE(hc::drivers::sim::parse_scenario("line.a.from = 1,2\nline.a.to = 1,2\n", "s.ini", sc, err));
  EXPECT_FALSE(hc::drivers::sim::parse_scenario("gain_steps = 10:9\n", "s.ini", sc, err));
  EXPECT_FALSE(hc::drivers::sim::parse_scenario("line.this-name-is-far-too-long-x.from = 1,2\n", "s.ini", sc, err));
  EXPECT_TRUE(hc::drivers::sim::parse_scenario("gain_steps = 10:1.5, 20:0.8\n", "s.ini", sc, err)) << err;
  ASSERT_EQ(sc.gain_steps.size(), 2u);
  EXPECT_EQ(sc.gain_steps[1].frame, 20u);
}

TEST(SimScenarios, NonFiniteAndUnrepresentableNumbersAreErrors) {
  // strtod takes "nan" and "inf", and NaN passes every range check; cast to int they were
  // undefined behaviour (found by tests/fuzz/fuzz_scenario.cpp).
  Scenario sc;
  std::string err;
  for (const char* text : {"width = nan\n", "frames = nan\n", "tilt_deg = nan\n", "line.a.hysteresis_mm = nan\n",
                           "dwell_s = nan,1\n", "zone.z.rect = 0,0,inf,1\n", "gain_steps = nan:1\n", "gain_steps = 1e20:1\n"}) {
    EXPECT_FALSE(hc::drivers::sim::parse_scenario(text, "s.ini", sc, err)) << text;
    EXPECT_NE(err.find("s.ini:1"), std::string::npos) << text << err;
  }
  EXPECT_TRUE(hc::drivers::sim::parse_scenario("gain_steps = 4294967295:1\n", "s.ini", sc, err)) << err;
}

TEST(SimScenarios, FpsIsZeroOrAtLeastOneFramePerSecond) {
  Scenario sc;
  std::string err;
  for (const char* text : {"fps = 0.5\n", "fps = 1e-20\n", "fps = -1\n", "fps = 241\n"}) {
    EXPECT_FALSE(hc::drivers::sim::parse_scenario(text, "s.ini", sc, err)) << text;
    EXPECT_NE(err.find("s.ini:1"), std::string::npos) << text << err;
  }
  for (const char* text : {"fps = 0\n", "fps = 1\n", "fps = 240\n"})
    EXPECT_TRUE(hc::drivers::sim::parse_scenario(text, "s.ini", sc, err)) << text << err;
}

}  // namespace
