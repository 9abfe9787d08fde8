#pragma once
/// The clock of a fixed-rate sender on DDS (the plant of `wbe sim --dds` in real time, the
/// latency bench's robot bridge): a sample is due `offset` seconds after the origin. A sender
/// that finds itself more than `backlog` samples late, after a stall of its own, does not publish
/// its backlog back to back: that burst would overwrite itself in the service's input history
/// (`InputQos(dds).depth` samples, the backlog to pass), and a robot's bridge never sends one.
/// The clock pauses instead: the origin moves on by the lateness, the sample is due now, the
/// next ones one period apart, and the stall is counted (docs/dds.md, "Pacing").
///
/// Setup: the constructor. Cycle: everything else (no allocation, no throw).

#include <chrono>
#include <cstdint>

namespace wbe::service::dds {

class SlotClock {
 public:
  using Clock = std::chrono::steady_clock;

  /// `period` [s] of the samples, `backlog` the samples a sender may be late before it pauses.
  SlotClock(Clock::time_point origin, double period, int backlog)
      : origin_(origin), period_(period), backlog_(backlog) {}

  /// When the sample due `offset` [s] after the origin is due.
  [[nodiscard]] Clock::time_point At(double offset) const {
    return origin_ + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(offset));
  }

  /// How late [s] the sample due at `offset` is at `now`. More than `backlog` periods: a stall,
  /// counted, and the clock pauses by it (the sample is then due at `now`).
  double Late(Clock::time_point now, double offset) {
    const double late = std::chrono::duration<double>(now - At(offset)).count();
    if (late > backlog_ * period_) {
      origin_ += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(late));
      ++stalls_;
      paused_ += late;
    }
    return late;
  }

  [[nodiscard]] int backlog() const { return backlog_; }
  [[nodiscard]] std::int64_t stalls() const { return stalls_; }
  [[nodiscard]] double paused() const { return paused_; }  ///< [s] in all

 private:
  Clock::time_point origin_;
  double period_;
  int backlog_;
  std::int64_t stalls_ = 0;
  double paused_ = 0.0;
};

}  // namespace wbe::service::dds
