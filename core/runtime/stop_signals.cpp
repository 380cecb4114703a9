#include "core/runtime/stop_signals.hpp"

#include <atomic>

namespace timerig {

namespace {
// Lock-free, so the handler may set it (a plain store, nothing else).
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) { g_signal.store(sig, std::memory_order_relaxed); }
}  // namespace

StopSignals::StopSignals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking read returns, and its caller sees the stop
  sigaction(SIGINT, &action, &previous_int_);
  sigaction(SIGTERM, &action, &previous_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

bool StopSignals::raised() { return g_signal.load(std::memory_order_relaxed) != 0; }

int StopSignals::signal_number() { return g_signal.load(std::memory_order_relaxed); }

void StopSignals::clear() { g_signal.store(0, std::memory_order_relaxed); }

void StopSignals::raise_for_test(int sig) { g_signal.store(sig, std::memory_order_relaxed); }

}  // namespace timerig
