#pragma once
/// Online F/T offset tracking (issue 13): per sensor, its 6-vector offset and drift rate,
/// estimated from the residual of the sub-model that the sensor alone bounds, over the samples a
/// hypothesis test judges contact-free. The method, its assumptions and the observability rule
/// are in docs/offset_tracking.md.
///
/// Per axis the state is (offset o [N or N m], drift d [per s]); the filter is the least-squares
/// line fit over the accepted samples (expanding memory) until its gains fall to those of the
/// critically damped alpha-beta filter of time constant tau, which it then keeps (fading memory).
///
/// Setup: the constructor, Adopt, Reset, SetSupports may allocate and throw EstimatorError.
/// Cycle: Update, Freeze never allocate, throw or lock.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "wbe/core/estimator.hpp"

namespace wbe::core {

/// What a sensor's offset is doing in the last sample.
enum class OffsetStatus {
  kTracking,      ///< observable: updated from contact-free samples (held during a contact)
  kFrozen,        ///< held on request (Freeze)
  kUnobservable,  ///< held: no contact-free sub-model bounded by this sensor alone (see doc)
};
/// tracking, frozen, unobservable (the names of the replay format and the status message).
std::string_view ToString(OffsetStatus status);

/// Configuration `estimator.offset_tracking` (docs/config.md).
struct OffsetTrackingOptions {
  bool enabled = false;
  double time_constant = 10.0;      ///< [s] tau of the steady-state (fading-memory) filter, > 0
  /// Chi-square bound on the 6-axis normalised innovation: above it the sample is a contact
  /// (22.46 is the 0.999 quantile for 6 degrees of freedom).
  double contact_threshold = 22.5;
  double noise_force = 0.5;         ///< [N] standard deviation of one force axis, model error incl.
  double noise_torque = 0.05;       ///< [N m] the same for one torque axis
  double hold_after_contact = 0.5;  ///< [s] after a rejected sample, no update for this long
  /// [s] rejected without a break for this long: the sensor is reported unobservable.
  double unobservable_after = 5.0;
  bool track_drift = true;  ///< false: offsets only (the drift state stays 0)
  /// [s] an accepted sample updates the filter only this long after it was taken, and is
  /// dropped when a sample of that span is rejected: the rising edge of a push, below the
  /// test's threshold, is never learnt (the published offset is the filter's, predicted to t).
  /// 0: every accepted sample updates at once. At most 10000 sample periods.
  double discard_before_contact = 0.1;
  /// Frames through which the world holds the robot (e.g. l_sole and r_sole when standing): a
  /// sensor whose leaf sub-model holds one is unobservable.
  std::vector<std::string> supports;
};

/// Per sensor, what the tracker knows.
struct SensorOffset {
  Vec6 offset = Vec6::Zero();  ///< [N; N m], URDF frame and direction: subtracted from the raw
  Vec6 drift = Vec6::Zero();   ///< [N/s; N m/s]
  OffsetStatus status = OffsetStatus::kTracking;
  /// The last sample's normalised innovation (chi-square, 6 dof); 0 when not computed.
  double test = 0.0;
  bool contact = false;   ///< the last computed test rejected the contact-free hypothesis
  double accepted = 0.0;  ///< accepted samples, capped where the gains reach steady state
};

class OffsetTracker {
 public:
  /// Setup: checks the options (ranges, support frames known) and finds each sensor's leaf
  /// sub-model. `initial`: the starting offsets (one per sensor; empty = zeros); `trusted`:
  /// they are as good as a converged estimate (from a file or a calibration), else the first
  /// contact-free samples set them. Throws EstimatorError naming the option or frame.
  /// `sample_period` [s]: the nominal period the gains are computed for.
  OffsetTracker(const Model& model, const OffsetTrackingOptions& options, double sample_period,
                std::span<const Vec6> initial, bool trusted);

  /// Cycle: after an estimate of the sample at t [s] whose inputs were usable (status kOk, IMU
  /// fresh): predicts every offset to t, tests each observable sensor's innovation and updates
  /// the accepted ones, and writes the offsets into `estimator` for the next sample.
  void Update(double t, Estimator* estimator);

  /// Cycle: stop (true) or resume (false) every update; frozen sensors report kFrozen.
  void Freeze(bool frozen);
  [[nodiscard]] bool frozen() const { return frozen_; }
  /// Setup: start over from `offsets` (one per sensor), drift 0; `trusted` as in the
  /// constructor. Unfreezes. Throws EstimatorError on a wrong count or a non-finite value.
  void Reset(std::span<const Vec6> offsets, bool trusted);

  [[nodiscard]] std::span<const SensorOffset> sensors() const { return sensors_; }
  /// Per sensor: the sub-model it alone bounds (kNone: none, always unobservable).
  [[nodiscard]] std::span<const SubModelIndex> leaf_submodel() const { return leaf_; }
  [[nodiscard]] const OffsetTrackingOptions& options() const { return options_; }

 private:
  /// Cycle: the test of sensor k's offset observation m (= offset + noise when contact-free)
  /// at t, and the queueing of an accepted one.
  void UpdateSensor(int k, double t, const Vec6& m);
  /// Cycle: the filter update of sensor k with its observation m taken at t_m.
  void Apply(int k, double t_m, const Vec6& m);
  /// Cycle: the variance of the filter's prediction `horizon` [s] past its last observation,
  /// in units of the noise variance R, after `accepted` samples (infinite: no estimate yet).
  [[nodiscard]] double PredictionVariance(double accepted, double horizon) const;
  /// Cycle: the filter's offset of sensor k predicted to t.
  [[nodiscard]] Vec6 Predicted(int k, double t) const;
  /// Cycle: the line-fit gains (offset, drift) after `accepted` samples, floored at steady state.
  void Gains(double accepted, double* g, double* h) const;

  OffsetTrackingOptions options_;
  std::vector<SensorOffset> sensors_;
  std::vector<SubModelIndex> leaf_;
  std::vector<char> supported_;   ///< per sensor: its leaf sub-model holds a support frame
  std::vector<double> rejected_since_;  ///< per sensor: start of the current rejection, or NaN
  std::vector<double> hold_until_;      ///< per sensor: no update before this time [s]
  /// Per sensor: the filter's offset at filter_time_ (the last applied observation's time).
  std::vector<Vec6> filter_offset_;
  std::vector<double> filter_time_;
  /// Per sensor, a ring of accepted observations not applied yet (discard_before_contact).
  int pending_capacity_ = 1;
  std::vector<double> pending_t_;  ///< [sensor * capacity + slot]
  std::vector<Vec6> pending_m_;
  std::vector<int> pending_head_, pending_count_;
  Vec6 noise_var_ = Vec6::Zero();  ///< per axis R [N^2, (N m)^2]
  double alpha_ = 0.0, beta_ = 0.0;  ///< steady-state gains
  double steady_count_ = 0.0;        ///< accepted-sample count where the gains reach them
  double period_ = 0.001;            ///< [s] nominal sample period
  double last_t_ = 0.0;
  bool started_ = false;
  bool frozen_ = false;
};

}  // namespace wbe::core
