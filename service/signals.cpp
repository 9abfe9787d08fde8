#include "service/signals.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <string>

namespace wbe::service {

namespace {

std::atomic<int> g_signal{0};
std::atomic<bool> g_stop{false};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

extern "C" void OnStopSignal(int signal) {
  int none = 0;
  // The first signal names the stop; later ones change nothing.
  (void)g_signal.compare_exchange_strong(none, signal);
  g_stop.store(true);
}

void Install(int signal, struct sigaction* old) {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  // Unconditionally, even over an inherited SIG_IGN (see signals.hpp).
  if (sigaction(signal, &action, old) != 0) {
    throw std::runtime_error("cannot install the handler of " + SignalName(signal) + ": " +
                             std::strerror(errno));
  }
}

}  // namespace

StopSignals::StopSignals() {
  g_signal.store(0);
  g_stop.store(false);
  Install(SIGINT, &old_int_);
  Install(SIGTERM, &old_term_);
}

StopSignals::~StopSignals() {
  (void)sigaction(SIGINT, &old_int_, nullptr);
  (void)sigaction(SIGTERM, &old_term_, nullptr);
}

bool StopRequested() { return g_stop.load(std::memory_order_relaxed); }

const std::atomic<bool>& StopFlag() { return g_stop; }

int StopSignal() { return g_signal.load(); }

std::string SignalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "signal " + std::to_string(signal);
  }
}

int ExitStatus(int signal) { return 128 + signal; }

StopRequestedError::StopRequestedError(int signal)
    : signal_(signal), what_("stopped by " + SignalName(signal)) {}

void ThrowIfStopRequested() {
  if (StopRequested()) {
    throw StopRequestedError(StopSignal());
  }
}

}  // namespace wbe::service
