// app/signals.cpp — SIGINT/SIGTERM set a stop flag the main loop polls; SIGPIPE is ignored.
#include "signals.hpp"

#include <csignal>

namespace hc::app {
namespace {
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void on_stop_signal(int) { g_stop.store(true); }
}  // namespace

void install_stop_signals() {
  struct sigaction sa{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  struct sigaction ign{};
  ign.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ign, nullptr);
}

const std::atomic<bool>& stop_requested() { return g_stop; }

}  // namespace hc::app
