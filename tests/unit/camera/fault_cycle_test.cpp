// tests/unit/camera/fault_cycle_test.cpp — camera unplug/stall/garbage through the real Appliance: detect, reopen, resume.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "appliance.hpp"
#include "cli.hpp"
#include "fake/fake_backends.hpp"
#include "faulty/faulty_camera.hpp"
#include "pattern/pattern_camera.hpp"
#include "support/temp_dir.hpp"

namespace hc::app {
namespace {

using drivers::FaultEvent;
using drivers::FaultKind;
using drivers::FaultSchedule;
using drivers::FaultyCamera;

struct Rig {
  hc::test::TempDir store{"hc_cam_fault_"};  // storage.dir; first, so destroyed after app
  drivers::FakeClock clock;
  std::unique_ptr<Appliance> app;
  FaultyCamera* cam = nullptr;  // owned by app
};

// A small, fast appliance on a pattern camera wrapped in the fault injector.
bool start(Rig& rig, const FaultSchedule& schedule, std::uint32_t timeout_ms = 1000) {
  Config cfg;
  std::string err;
  const std::string dir = rig.store.path();
  const std::vector<std::string> sets = {
      "camera.width=160", "camera.height=120", "camera.focal_px=128.4", "camera.cx=79.5", "camera.cy=59.5",
      "run.max_disparity=16", "camera.fps=15", "camera.format=gray8", "status.enabled=false", "modbus.tcp.port=0",
      "console.device=none", "gpio.driver=null",
      "storage.dir=" + dir, "camera.timeout_ms=" + std::to_string(timeout_ms)};
  if (!load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", sets, cfg, err)) {
    ADD_FAILURE() << err;
    return false;
  }
  hal::CameraInfo info;
  info.width = 160;
  info.height = 120;
  info.format = hal::PixelFormat::gray8;
  info.focal_px = 128.4;
  info.cx_px = 79.5;
  info.cy_px = 59.5;
  info.baseline_mm = 120;
  info.fps = 15;  // paced on the fake clock: 66.7 ms per frame
  auto fc = std::make_unique<FaultyCamera>(std::make_unique<drivers::PatternCamera>(info, rig.clock), rig.clock, schedule);
  rig.cam = fc.get();
  rig.app = std::make_unique<Appliance>();
  if (!rig.app->init(cfg, err, std::move(fc), &rig.clock)) {
    ADD_FAILURE() << err;
    return false;
  }
  return true;
}

bool faulted(const Appliance& a) { return (a.status_bits() & kStatusCameraFault) != 0; }

bool log_contains(Appliance& a, const char* text, char level) {
  EventLog::Entry e[EventLog::kEntries];
  const int n = a.log().copy_out(e, EventLog::kEntries);
  for (int i = 0; i < n; ++i)
    if (e[i].level == level && std::strstr(e[i].text, text)) return true;
  return false;
}

TEST(CamFaultCycle, UnplugDetectedReopenedWithBackoffAndCountingResumes) {
  FaultSchedule s;
  ASSERT_TRUE(s.add({FaultKind::unplug, 20, 5000}));
  Rig rig;
  ASSERT_TRUE(start(rig, s));
  Appliance& a = *rig.app;
  for (int i = 0; i < 20; ++i) ASSERT_EQ(a.step(), StepResult::frame);
  a.totals().line(0).in = 7;  // counts so far: must survive the fault
  a.totals().line(0).out = 3;
  const std::uint32_t frames_before = a.snapshot().frames;
  ASSERT_FALSE(faulted(a));

  const std::uint64_t t0 = rig.clock.now_us();
  ASSERT_EQ(a.step(), StepResult::no_frame);  // the grab that finds the camera gone
  EXPECT_TRUE(faulted(a)) << "unplug must set the fault bit at once";
  EXPECT_TRUE(a.snapshot().status_bits & kStatusCameraFault);
  EXPECT_EQ(a.faults().camera_disconnects, 1u);
  EXPECT_TRUE(log_contains(a, "camera fault", 'E'));

  // Reopen attempts while unplugged: record when each was refused.
  std::vector<std::uint64_t> attempts_ms;
  std::uint32_t refused = rig.cam->counters().refused_opens;
  attempts_ms.push_back(0);
  EXPECT_EQ(refused, 1u);  // the first reopen is immediate
  while (rig.clock.now_us() - t0 < 4900000u) {
    EXPECT_EQ(a.step(), StepResult::no_frame);
    EXPECT_TRUE(faulted(a));
    if (rig.cam->counters().refused_opens != refused) {
      refused = rig.cam->counters().refused_opens;
      attempts_ms.push_back((rig.clock.now_us() - t0) / 1000u);
    }
  }
  // Backoff 250 ms doubling: attempts at 0, 250, 750, 1750, 3750 ms (each within one 10 ms step).
  const std::uint64_t expect_ms[] = {0, 250, 750, 1750, 3750};
  ASSERT_EQ(attempts_ms.size(), 5u);
  for (std::size_t i = 0; i < attempts_ms.size(); ++i) {
    EXPECT_GE(attempts_ms[i], expect_ms[i]);
    EXPECT_LE(attempts_ms[i], expect_ms[i] + 20);
  }
  // The camera comes back at 5 s; the next attempt (7750 ms) opens it and frames flow again.
  int steps = 0;
  while (faulted(a) && steps++ < 2000) (void)a.step();
  ASSERT_FALSE(faulted(a));
  const std::uint64_t back_ms = (rig.clock.now_us() - t0) / 1000u;
  EXPECT_GE(back_ms, 7750u);
  EXPECT_LE(back_ms, 7800u);
  EXPECT_TRUE(log_contains(a, "tracks reset, counts kept", 'I'));
  for (int i = 0; i < 10; ++i) ASSERT_EQ(a.step(), StepResult::frame);
  const Snapshot snap = a.snapshot();
  EXPECT_EQ(snap.frames, frames_before + 1 + 10);
  EXPECT_EQ(snap.lines[0].in, 7u);
  EXPECT_EQ(snap.lines[0].out, 3u);
  EXPECT_EQ(snap.n_tracks, 0u);
  EXPECT_EQ(snap.faults.camera_disconnects, 1u);
  EXPECT_EQ(rig.cam->counters().opens, 2u);  // init + the successful reopen
}

// A stalled camera (grab keeps timing out) is a fault within 1 s at the default
// camera.timeout_ms = 1000, and recovers by itself when frames come again.
TEST(CamFaultCycle, StallDetectedWithinOneSecond) {
  FaultSchedule s;
  ASSERT_TRUE(s.add({FaultKind::stall, 10, 2500}));
  Rig rig;
  ASSERT_TRUE(start(rig, s, 1000));
  Appliance& a = *rig.app;
  for (int i = 0; i < 10; ++i) ASSERT_EQ(a.step(), StepResult::frame);
  const std::uint64_t t0 = rig.clock.now_us();
  while (!faulted(a) && rig.clock.now_us() - t0 < 3000000u) EXPECT_EQ(a.step(), StepResult::no_frame);
  ASSERT_TRUE(faulted(a));
  const std::uint64_t detect_ms = (rig.clock.now_us() - t0) / 1000u;
  EXPECT_LE(detect_ms, 1000u) << "stall detection latency";
  EXPECT_GE(detect_ms, 800u) << "must not fault on a short gap";
  EXPECT_EQ(a.faults().camera_timeouts, 1u);
  EXPECT_TRUE(log_contains(a, "camera fault: timeout", 'E'));
  int steps = 0;
  while (faulted(a) && steps++ < 500) (void)a.step();
  ASSERT_FALSE(faulted(a));
  EXPECT_GE((rig.clock.now_us() - t0) / 1000u, 2500u);
  EXPECT_EQ(a.step(), StepResult::frame);
}

// Garbage frames are frames: no fault, no crash, the pipeline keeps stepping.
TEST(CamFaultCycle, GarbageFramesDoNotFaultOrCrash) {
  FaultSchedule s;
  ASSERT_TRUE(s.add({FaultKind::garbage, 5, 30}));
  Rig rig;
  ASSERT_TRUE(start(rig, s));
  for (int i = 0; i < 60; ++i) ASSERT_EQ(rig.app->step(), StepResult::frame);
  EXPECT_FALSE(faulted(*rig.app));
  EXPECT_EQ(rig.cam->counters().garbage_frames, 30u);
}

// 1,000 unplug/replug cycles: every one detected and recovered, nothing leaks (RSS flat; the
// ASan build runs this under LeakSanitizer).
TEST(CamFaultCycle, ThousandDisconnectCyclesNoCrashNoLeak) {
  FaultSchedule s;
  s.repeat = true;
  ASSERT_TRUE(s.add({FaultKind::unplug, 3, 300}));
  Rig rig;
  ASSERT_TRUE(start(rig, s));
  Appliance& a = *rig.app;
  std::uint64_t rss_after_warmup_kb = 0;
  std::uint32_t recoveries = 0;
  bool was_faulted = false;
  for (int step = 0; recoveries < 1000 && step < 200000; ++step) {
    (void)a.step();
    const bool f = faulted(a);
    if (was_faulted && !f) ++recoveries;
    was_faulted = f;
    if (recoveries == 20 && rss_after_warmup_kb == 0) rss_after_warmup_kb = peak_rss_kb();
  }
  EXPECT_EQ(recoveries, 1000u);
  EXPECT_EQ(a.faults().camera_disconnects, 1000u);
  EXPECT_EQ(rig.cam->counters().unplugs, 1000u);
  EXPECT_EQ(rig.cam->counters().opens, 1001u);
  const std::uint64_t rss_end_kb = peak_rss_kb();
  EXPECT_LE(rss_end_kb, rss_after_warmup_kb + 512) << "peak RSS grew over 980 cycles";
  (void)a.step();
}

TEST(CamFaultSchedule, ParsesAndRejects) {
  FaultSchedule s;
  std::string_view bad;
  ASSERT_TRUE(drivers::parse_fault_schedule("unplug:30:2000, stall:10:1500,garbage:5:3", s, bad));
  ASSERT_EQ(s.count, 3);
  EXPECT_EQ(s.events[1].kind, FaultKind::stall);
  EXPECT_EQ(s.events[1].after_frames, 10u);
  EXPECT_EQ(s.events[2].length, 3u);
  EXPECT_FALSE(drivers::parse_fault_schedule("unplug:30", s, bad));
  EXPECT_EQ(bad, "unplug:30");
  EXPECT_FALSE(drivers::parse_fault_schedule("melt:1:2", s, bad));
  EXPECT_FALSE(drivers::parse_fault_schedule("stall:x:2", s, bad));
  // Capacity: the 17th event does not fit.
  std::string many;
  for (int i = 0; i < FaultSchedule::kMaxEvents + 1; ++i) many += (i ? "," : "") + std::string("stall:1:1");
  EXPECT_FALSE(drivers::parse_fault_schedule(many, s, bad));
  FaultSchedule full;
  for (int i = 0; i < FaultSchedule::kMaxEvents; ++i) ASSERT_TRUE(full.add({}));
  EXPECT_FALSE(full.add({}));
  EXPECT_EQ(full.count, FaultSchedule::kMaxEvents);
}

}  // namespace
}  // namespace hc::app
