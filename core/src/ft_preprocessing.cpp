// F/T preprocessing and the estimator's causal filters (docs/estimator.md).

#include "ft_preprocessing.hpp"

#include <algorithm>
#include <limits>

namespace wbe::core::detail {

namespace {
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

bool FtSizesOk(const EstimatorInput& in, int nsensors) {
  return static_cast<int>(in.ft.size()) == nsensors &&
         (in.ft_time.empty() || static_cast<int>(in.ft_time.size()) == nsensors) &&
         (in.ft_temperature.empty() || static_cast<int>(in.ft_temperature.size()) == nsensors) &&
         (in.ft_length.empty() || static_cast<int>(in.ft_length.size()) == nsensors);
}

double LowpassGain(double cutoff_hz, double period) {
  if (cutoff_hz <= 0.0) {
    return 1.0;
  }
  return 1.0 - std::exp(-kTwoPi * cutoff_hz * period);
}

SensorHealth PreprocessFt(const EstimatorOptions& options, const EstimatorInput& in, int i,
                          bool with_offset, Vec6* value) {
  if (!in.ft_length.empty() && in.ft_length[i] != 6) {
    return SensorHealth::kBadSize;
  }
  const Vec6& raw = in.ft[i];
  if (!Finite(raw)) {
    return SensorHealth::kNonFinite;
  }
  const FtPreprocessing* p = options.ft.empty() ? nullptr : &options.ft[i];
  if (p != nullptr && p->use_saturation && (raw.array().abs() >= p->saturation.array()).any()) {
    return SensorHealth::kSaturated;
  }
  if (!in.ft_time.empty() && std::isfinite(in.ft_time[i]) &&
      in.t - in.ft_time[i] > options.stale_after) {
    return SensorHealth::kStale;
  }
  if (p == nullptr) {
    *value = raw;
    return SensorHealth::kOk;
  }
  Vec6 y = p->use_calibration ? Vec6(p->calibration * raw) : raw;
  if (with_offset) {
    y -= p->offset;
  }
  if (!p->temperature_coefficient.isZero(0.0)) {
    const double T = in.ft_temperature.empty() ? std::numeric_limits<double>::quiet_NaN()
                                               : in.ft_temperature[i];
    if (!std::isfinite(T)) {
      return SensorHealth::kNonFinite;
    }
    y -= p->temperature_coefficient * (T - p->reference_temperature);
  }
  *value = y;
  return SensorHealth::kOk;
}

FtLowpass::FtLowpass(const EstimatorOptions& options, int nsensors)
    : state_(nsensors, Vec6::Zero()), started_(nsensors, 0), gain_(nsensors, 1.0) {
  for (std::size_t i = 0; i < options.ft.size(); ++i) {
    gain_[i] = LowpassGain(options.ft[i].lowpass_cutoff_hz, options.sample_period);
  }
}

Vec6 FtLowpass::Step(int i, const Vec6& x) {
  if (gain_[i] >= 1.0) {
    return x;
  }
  if (!started_[i]) {
    state_[i] = x;
    started_[i] = 1;
  } else {
    state_[i] += gain_[i] * (x - state_[i]);
  }
  return state_[i];
}

void FtLowpass::RestartAll() { std::fill(started_.begin(), started_.end(), 0); }

DerivativeFilter::DerivativeFilter(int nq, double gain, double period)
    : q_prev_(VecX::Zero(nq)),
      dq_(VecX::Zero(nq)),
      ddq_(VecX::Zero(nq)),
      gain_(gain),
      period_(period) {}

void DerivativeFilter::Step(const VecX& q) {
  if (!started_) {
    q_prev_ = q;
    dq_.setZero();
    ddq_.setZero();
    started_ = true;
    return;
  }
  const double T = period_;
  const double g = gain_;
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double v = (q[j] - q_prev_[j]) / T;
    const double dq_new = dq_[j] + g * (v - dq_[j]);
    const double a = (dq_new - dq_[j]) / T;
    ddq_[j] += g * (a - ddq_[j]);
    dq_[j] = dq_new;
  }
  q_prev_ = q;
}

}  // namespace wbe::core::detail
