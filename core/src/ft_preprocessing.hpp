#pragma once
// Internal (never installed): F/T preprocessing (docs/estimator.md, "F/T preprocessing") and
// the two causal filters of the estimator (the F/T low-pass, the encoder derivatives).

#include <cmath>
#include <vector>

#include "wbe/core/estimator.hpp"

namespace wbe::core::detail {

/// True when every coefficient is finite (a plain loop: cheaper than Eigen's allFinite()).
template <typename Derived>
bool Finite(const Eigen::DenseBase<Derived>& v) {
  bool ok = true;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    ok = ok && std::isfinite(v.derived().coeff(i));
  }
  return ok;
}

/// True when every value of a base (or IMU) motion is finite.
inline bool Finite(const BaseMotion& m) {
  return Finite(m.proper_acceleration) && Finite(m.angular_velocity) &&
         Finite(m.angular_acceleration);
}

/// True when the sample's per-sensor arrays have one entry per sensor (the optional ones may
/// be empty).
bool FtSizesOk(const EstimatorInput& in, int nsensors);

/// Gain of the discrete first-order low-pass y += a (x - y) for cutoff `cutoff_hz` at period
/// `period` [s]: a = 1 - exp(-2 pi f_c T); 1 (pass-through) when cutoff_hz <= 0.
double LowpassGain(double cutoff_hz, double period);

/// Cycle: health of sensor i's raw reading (stage 1: size, finite, saturation, staleness) and,
/// when kOk, its value after calibration, offset (when `with_offset`) and temperature
/// (stages 2-4), in the sensor's URDF frame and direction, [f; n] in N and N m. No filter.
SensorHealth PreprocessFt(const EstimatorOptions& options, const EstimatorInput& in, int i,
                          bool with_offset, Vec6* value);

/// Stage 5: one first-order low-pass per sensor. Cycle, except the constructor.
class FtLowpass {
 public:
  FtLowpass() = default;
  /// Setup: gains from options.ft (none: pass-through).
  FtLowpass(const EstimatorOptions& options, int nsensors);
  /// Cycle: filters sensor i's valid reading x (the first one after a restart passes).
  [[nodiscard]] Vec6 Step(int i, const Vec6& x);
  /// Cycle: sensor i restarts from its next valid reading.
  void Restart(int i) { started_[i] = 0; }
  void RestartAll();

 private:
  std::vector<Vec6> state_;
  std::vector<char> started_;
  std::vector<double> gain_;
};

/// dq and ddq from encoder positions (docs/estimator.md, "Joint velocities and accelerations
/// from encoders"): backward differences, each through a first-order low-pass. It starts from
/// rest. Cycle, except the constructor.
class DerivativeFilter {
 public:
  DerivativeFilter() = default;
  /// Setup: nq joints, low-pass gain (LowpassGain), sample period [s].
  DerivativeFilter(int nq, double gain, double period);
  /// Cycle: advances by one sample q (nq, rad or m).
  void Step(const VecX& q);
  void Reset() { started_ = false; }
  [[nodiscard]] const VecX& dq() const { return dq_; }    ///< [rad/s]
  [[nodiscard]] const VecX& ddq() const { return ddq_; }  ///< [rad/s^2]

 private:
  VecX q_prev_, dq_, ddq_;
  bool started_ = false;
  double gain_ = 1.0;
  double period_ = 0.001;
};

}  // namespace wbe::core::detail
