// tests/fuzz/fuzz_config.cpp — arbitrary text as a site file (Config::load_text/load_file over board.conf, --set, camera.faults): errors are values.
// Invariants: a failed load says "FILE:LINE: why" with the line inside the text; a loaded file
// written back with to_file_text() (what the console's `config save` stores) loads again to the
// same values; over the host-sim board.conf, a configuration that validates turns into a
// PipelineConfig or an error message, never an abort; load_file() agrees with load_text() and
// refuses a NUL byte; --set and the camera.faults parser take any line.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "cli.hpp"
#include "config/config.hpp"
#include "drivers_factory.hpp"
#include "faulty/faulty_camera.hpp"
#include "pipeline_config.hpp"

namespace {

using hc::app::Config;

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_config: %s %s\n", what, detail.c_str());
  std::abort();
}

const Config& board() {
  static const Config* c = [] {
    auto* n = new Config;
    std::string err;
    if (!n->load_file(std::string(HC_SOURCE_DIR) + "/board/host-sim/board.conf", err)) fail("board.conf:", err);
    return n;
  }();
  return *c;
}

// "ORIGIN:LINE: why" with 1 <= LINE <= lines.
void check_located(const std::string& err, const std::string& origin, int lines) {
  if (err.compare(0, origin.size() + 1, origin + ":") != 0) fail("error without its file:", err);
  std::size_t i = origin.size() + 1;
  long line = 0;
  while (i < err.size() && err[i] >= '0' && err[i] <= '9' && line < 100000000) line = line * 10 + (err[i++] - '0');
  if (line < 1 || line > lines || err.compare(i, 2, ": ") != 0 || err.size() <= i + 2) fail("error without a valid line:", err);
}

int count_lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n + (text.empty() || text.back() == '\n' ? 0 : 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const int lines = count_lines(text);
  std::string err;

  // The text alone, and written back as `config save` would.
  Config site;
  const bool ok = site.load_text(text, "site.conf", err);
  if (!ok) {
    check_located(err, "site.conf", lines);
  } else {
    const std::string saved = site.to_file_text();
    Config back;
    if (!back.load_text(saved, "saved.conf", err)) fail("to_file_text() output does not load:", err + "\n" + saved);
    if (back.to_file_text() != saved) fail("to_file_text() does not round-trip:", saved + "---\n" + back.to_file_text());
    (void)site.dump();
  }

  // load_file() on the same bytes.
  {
    static const std::string path = "/tmp/fuzz_config." + std::to_string(::getpid()) + ".conf";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) fail("cannot write", path);
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    Config file;
    std::string ferr;
    const bool fok = file.load_file(path, ferr);
    if (text.find('\0') != std::string::npos) {
      if (fok || ferr != path + ":1: not a text file (NUL byte)") fail("a NUL byte was not refused:", ferr);
    } else if (fok != ok) {
      fail("load_file and load_text disagree:", ferr);
    } else if (!fok) {
      check_located(ferr, path, lines);
    }
  }

  // Over the board's configuration, as `headcount run --config` layers it; then what the appliance does with it.
  Config cfg = board();
  err.clear();
  if (!cfg.load_text(text, "site.conf", err)) {
    check_located(err, "site.conf", lines);
  } else if (!cfg.validate(err)) {
    if (err.empty()) fail("validate() failed without a message");
  } else {
    const hc::hal::CameraInfo info = hc::app::camera_info_from_config(cfg);
    auto pc = std::make_unique<hc::fw::PipelineConfig>();
    err.clear();
    if (!hc::app::make_pipeline_config(cfg, info, *pc, err) && err.empty()) fail("make_pipeline_config failed without a message");
    hc::drivers::FaultSchedule s;
    std::string_view bad;
    (void)hc::drivers::parse_fault_schedule(cfg.get_str("camera.faults"), s, bad);
    for (const char* prefix : {"line", "zone"}) (void)cfg.instances(prefix);
  }

  // Each of the first lines as a --set, and the whole text as a fault schedule.
  std::size_t start = 0;
  for (int i = 0; i < 4 && start <= text.size(); ++i) {
    const std::size_t nl = text.find('\n', start);
    const std::string one = text.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
    start = nl == std::string::npos ? text.size() + 1 : nl + 1;
    Config c;
    std::string e;
    if (!c.set_assignment(one, "--set", e) && e.compare(0, 7, "--set: ") != 0) fail("--set error without its origin:", e);
  }
  hc::drivers::FaultSchedule s;
  std::string_view bad;
  if (!hc::drivers::parse_fault_schedule(text, s, bad) &&
      (bad.data() < text.data() || bad.data() + bad.size() > text.data() + text.size()))
    fail("parse_fault_schedule: `bad` is not inside the text");
  if (s.count < 0 || s.count > hc::drivers::FaultSchedule::kMaxEvents) fail("fault schedule count out of range");
  return 0;
}
