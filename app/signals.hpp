// app/signals.hpp — SIGINT/SIGTERM set a stop flag the main loop polls; SIGPIPE is ignored.
#pragma once
#include <atomic>

namespace hc::app {
void install_stop_signals();
const std::atomic<bool>& stop_requested();
}  // namespace hc::app
