#pragma once
/// Hold, then ramp, then zero (issue 15, item 2): what the controller step does with its
/// setpoints when samples come late or their estimates are unusable. Time is the caller's
/// steady clock in seconds; t_f is the time of the last fresh sample (a usable estimate), P the
/// sample period:
///
///   t_f < now <= t_f + 1.5 P                   control: the setpoints of the latest estimate
///   ... <= t_f + (1 + grace_periods) P          hold: the last setpoints, unchanged
///   ... <= that + ramp_time                     ramp: the last setpoints times a linear 1 -> 0
///   later                                      zero
///
/// Half a period of jitter is tolerated before a hold. A hold ends with the next fresh sample;
/// once the ramp has begun the setpoints follow the ramp, then stay zero, until
/// `resume_samples` fresh samples in a row (each at most 1.5 P after the previous) have come.
///
/// Setup: the constructor. Cycle: Sample, Tick and the accessors (no allocation, no throw).

#include <cstdint>
#include <string_view>

namespace wbe::core {

/// controller.late_samples (docs/config.md).
struct SetpointGuardOptions {
  double period = 0.001;        ///< P, the sample period [s], > 0
  double grace_periods = 2.0;   ///< the hold, from the sample's due time t_f + P [periods], >= 0
  double ramp_time = 0.010;     ///< [s] from the hold's end to zero, >= 0
  int resume_samples = 3;       ///< fresh samples in a row that end a ramp or zero, >= 1
};

enum class SetpointState { kControl, kHold, kRamp, kZero };

/// "control", "hold", "ramp" or "zero".
std::string_view ToString(SetpointState state);

/// Counts since the start.
struct SetpointGuardCounts {
  std::uint64_t late_samples = 0;  ///< samples that came more than 1.5 P after the previous one
  std::uint64_t holds = 0;         ///< times the setpoints were held
  std::uint64_t ramps = 0;         ///< times the ramp to zero began
  std::uint64_t resumes = 0;       ///< times control resumed after a ramp
};

class SetpointGuard {
 public:
  /// Setup: throws std::invalid_argument naming the option when one is out of range.
  explicit SetpointGuard(const SetpointGuardOptions& options = {});

  /// Cycle: a sample arrived at `now` [s]; `fresh`: its estimate is usable. Afterwards
  /// state() says whether the setpoints come from it (kControl) or from the guard (scale()).
  void Sample(double now, bool fresh);
  /// Cycle: no sample; advances hold, ramp and zero to `now` [s]. Returns true when scale()
  /// changed (the setpoints must be published again).
  bool Tick(double now);
  /// Cycle: zero now, as past the deadline (a restart of the caller's clock); resume_samples
  /// fresh samples in a row, counted from here, end it. No-op before the first fresh sample.
  void Zero();

  [[nodiscard]] SetpointState state() const { return state_; }
  /// The factor on the held setpoints: 1 (control, hold), 1 -> 0 (ramp), 0 (zero).
  [[nodiscard]] double scale() const { return scale_; }
  [[nodiscard]] const SetpointGuardCounts& counts() const { return counts_; }
  [[nodiscard]] const SetpointGuardOptions& options() const { return options_; }
  /// When the setpoints reach zero if no fresh sample comes [s] (meaningless before one came).
  [[nodiscard]] double zero_time() const { return ramp_start() + options_.ramp_time; }

 private:
  [[nodiscard]] double ramp_start() const;

  SetpointGuardOptions options_;
  SetpointState state_ = SetpointState::kControl;
  double scale_ = 1.0;
  bool started_ = false;     ///< a fresh sample has come
  double last_fresh_ = 0.0;  ///< t_f [s]
  double last_sample_ = 0.0;
  bool sampled_ = false;
  int fresh_run_ = 0;        ///< fresh samples in a row during a ramp or zero
  SetpointGuardCounts counts_;
};

}  // namespace wbe::core
