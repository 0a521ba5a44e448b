// app/counters.hpp — running in/out totals per count line, fed by the pipeline's crossing events.
#pragma once
#include "state.hpp"

namespace hc::app {

// Totals never decrease except by an explicit reset. At UINT32_MAX a total stays there
// (saturates) rather than wrapping to zero.
class CountTotals {
 public:
  void set_line_count(int n) { n_lines_ = n < 0 ? 0 : (n > hc::cap::kMaxLines ? hc::cap::kMaxLines : n); }
  int line_count() const { return n_lines_; }
  void apply(const fw::PipelineOutput& out) {
    for (int i = 0; i < out.n_events; ++i) {
      const fw::CrossingEvent& e = out.events[i];
      if (e.line >= n_lines_) continue;
      std::uint32_t& t = e.direction == fw::Direction::in ? lines_[e.line].in : lines_[e.line].out;
      if (t != 0xFFFFFFFFu) ++t;
    }
  }
  const LineTotals& line(int i) const { return lines_[i]; }
  LineTotals& line(int i) { return lines_[i]; }
  void reset() {
    for (auto& l : lines_) l = LineTotals{};
  }

 private:
  int n_lines_ = 0;
  LineTotals lines_[hc::cap::kMaxLines];
};

}  // namespace hc::app
