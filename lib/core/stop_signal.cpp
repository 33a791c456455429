#include "core/stop_signal.h"

#include <atomic>
#include <csignal>

namespace tempo {

namespace {
std::atomic<bool> g_stop_requested{false};
extern "C" void OnStopSignal(int) { g_stop_requested = true; }
}  // namespace

StopSignals::StopSignals() {
  g_stop_requested = false;
  old_int_ = std::signal(SIGINT, OnStopSignal);
  old_term_ = std::signal(SIGTERM, OnStopSignal);
}

StopSignals::~StopSignals() {
  std::signal(SIGINT, old_int_);
  std::signal(SIGTERM, old_term_);
}

bool StopRequested() { return g_stop_requested.load(std::memory_order_relaxed); }

}  // namespace tempo
