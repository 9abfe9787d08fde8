#pragma once
/// Real-time options of `wbe serve` (dds.realtime, `wbe serve --rt`; docs/serve_performance.md)
/// and of the plant's pacing (`wbe sim --dds --realtime --rt`; docs/sim.md):
/// SCHED_FIFO at a priority, mlockall and a CPU affinity, asked for once at setup, before the
/// DDS participant exists, so that Cyclone's threads inherit them. When the system refuses
/// (no CAP_SYS_NICE, a memlock limit, a CPU outside the set), it is said once on the log and the
/// service runs on without it.

#include <cstdio>
#include <string>

#include "service/config.hpp"

namespace wbe::service {

/// What the system granted.
struct RealtimeGranted {
  bool fifo = false;    ///< SCHED_FIFO at the configured priority
  bool locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  bool pinned = false;  ///< affinity to the configured CPU
  /// One line: "SCHED_FIFO 80, memory locked, CPU 1" or what was refused and why.
  std::string summary;
};

/// Setup: asks for what `rt` says (nothing unless rt.enabled); logs what it got and each
/// refusal in one line on `log`, "<who>: real time: ...". Never throws for a refusal.
RealtimeGranted ApplyRealtime(const RealtimeConfig& rt, std::FILE* log,
                              const char* who = "wbe serve");

}  // namespace wbe::service
