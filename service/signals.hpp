#pragma once
/// Stopping a long-running `wbe` command on SIGINT or SIGTERM (docs/sim.md, "Stopping").
///
/// A command that loops (sim, sim --dds, experiment, replay, serve, echo) holds one StopSignals
/// for its run; its loop checks StopRequested() once per step, sample or chunk, finishes the
/// line it is writing, releases its DDS entities, prints its summary naming SignalName() and
/// exits with ExitStatus() (128 + signal: 130 for SIGINT, 143 for SIGTERM). Waits that could
/// block a step (service/dds/plant_link.hpp: PollUntil) call ThrowIfStopRequested().
///
/// The handlers are installed with sigaction unconditionally: a process started with `&` from a
/// non-interactive shell inherits SIGINT as ignored (SIG_IGN), and must still stop on it.
/// The handler only stores the signal number in a lock-free atomic (async-signal-safe). A
/// second signal does not kill the process: the stop in progress still finishes its line.

#include <atomic>
#include <csignal>
#include <exception>
#include <string>

namespace wbe::service {

/// Setup: installs the SIGINT and SIGTERM handlers (SA_RESTART) and clears any earlier stop;
/// the destructor restores the dispositions found. One at a time per process.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

/// Cycle: true once SIGINT or SIGTERM arrived under a StopSignals.
[[nodiscard]] bool StopRequested();
/// The flag behind StopRequested(), for APIs that take a stop flag (dds::Service::Run).
[[nodiscard]] const std::atomic<bool>& StopFlag();
/// The signal that requested the stop (SIGINT, SIGTERM), 0 when none.
[[nodiscard]] int StopSignal();
/// "SIGINT", "SIGTERM", or "signal N"; for StopSignal() by default.
[[nodiscard]] std::string SignalName(int signal = StopSignal());
/// The exit status of a command stopped by `signal`: 128 + signal (130 SIGINT, 143 SIGTERM).
[[nodiscard]] int ExitStatus(int signal = StopSignal());

/// Thrown by ThrowIfStopRequested(): unwinds a wait or a step out to the command, which reports
/// the stop. Derives from std::exception only, so that `catch (const std::runtime_error&)`
/// sites that add context to errors let it through.
class StopRequestedError : public std::exception {
 public:
  explicit StopRequestedError(int signal);
  [[nodiscard]] const char* what() const noexcept override { return what_.c_str(); }
  [[nodiscard]] int signal() const { return signal_; }

 private:
  int signal_;
  std::string what_;
};

/// Cycle: throws StopRequestedError when StopRequested().
void ThrowIfStopRequested();

}  // namespace wbe::service
