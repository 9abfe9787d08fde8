// Online F/T offset tracking: per sensor and axis a line fit (offset, drift) over the samples
// the contact test accepts (docs/offset_tracking.md has the equations).

#include "wbe/core/offset_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wbe::core {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Expanding-memory least-squares line fit after k accepted samples (k = 0 for the first):
/// g = 2 (2k + 1) / ((k + 2)(k + 1)), h = 6 / ((k + 2)(k + 1)); h = 0 for the first sample.
void LineFitGains(double k, double* g, double* h) {
  *g = 2.0 * (2.0 * k + 1.0) / ((k + 2.0) * (k + 1.0));
  *h = k < 0.5 ? 0.0 : 6.0 / ((k + 2.0) * (k + 1.0));
}

/// Setup: throws when a number option is not finite and > 0 (>= 0 when `zero_ok`).
void CheckPositive(double v, const char* name, bool zero_ok = false) {
  const bool ok = std::isfinite(v) && (zero_ok ? v >= 0.0 : v > 0.0);
  if (!ok) {
    throw EstimatorError(std::string("offset tracking: ") + name + " must be a finite number " +
                         (zero_ok ? ">= 0" : "> 0") + ", got " + std::to_string(v));
  }
}

}  // namespace

std::string_view ToString(OffsetStatus status) {
  switch (status) {
    case OffsetStatus::kTracking:
      return "tracking";
    case OffsetStatus::kFrozen:
      return "frozen";
    case OffsetStatus::kUnobservable:
      return "unobservable";
  }
  return "unknown";
}

OffsetTracker::OffsetTracker(const Model& model, const OffsetTrackingOptions& options,
                             double sample_period, std::span<const Vec6> initial, bool trusted)
    : options_(options), period_(sample_period) {
  CheckPositive(options.time_constant, "time_constant");
  CheckPositive(options.contact_threshold, "contact_threshold");
  CheckPositive(options.noise_force, "noise_force");
  CheckPositive(options.noise_torque, "noise_torque");
  CheckPositive(options.hold_after_contact, "hold_after_contact", true);
  CheckPositive(options.unobservable_after, "unobservable_after");
  CheckPositive(sample_period, "sample_period");
  if (options.time_constant < 10.0 * sample_period) {
    throw EstimatorError("offset tracking: time_constant (" +
                         std::to_string(options.time_constant) +
                         " s) must be at least 10 sample periods");
  }
  const int ns = static_cast<int>(model.sensors().size());
  const int nsub = static_cast<int>(model.submodels().size());

  // Support frames -> the sub-models they hold down.
  std::vector<char> support_sub(static_cast<std::size_t>(nsub), 0);
  for (const std::string& name : options.supports) {
    const auto f = model.FindFrame(name);
    if (!f) {
      throw EstimatorError("offset tracking: support '" + name +
                           "' is not a link or frame of " + model.source());
    }
    support_sub[static_cast<std::size_t>(model.SubModelOfFrame(*f))] = 1;
  }

  // Each sensor's leaf: a sub-model it alone bounds, the distal one first.
  leaf_.assign(static_cast<std::size_t>(ns), kNone);
  supported_.assign(static_cast<std::size_t>(ns), 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (SubModelIndex s = 0; s < nsub; ++s) {
      const SubModel& sm = model.submodels()[s];
      if (sm.sensors.size() != 1 || sm.sensors[0].on_child_side != (pass == 0)) {
        continue;
      }
      const auto k = static_cast<std::size_t>(sm.sensors[0].sensor);
      if (leaf_[k] == kNone) {
        leaf_[k] = s;
        supported_[k] = support_sub[static_cast<std::size_t>(s)];
      }
    }
  }

  noise_var_.head<3>().setConstant(options.noise_force * options.noise_force);
  noise_var_.tail<3>().setConstant(options.noise_torque * options.noise_torque);
  // Steady state: the critically damped alpha-beta filter with both poles at
  // lambda = exp(-T / tau): alpha = 1 - lambda^2, beta = (1 - lambda)^2; without drift the
  // first-order filter alpha = 1 - lambda.
  const double lambda = std::exp(-sample_period / options.time_constant);
  alpha_ = options.track_drift ? 1.0 - lambda * lambda : 1.0 - lambda;
  beta_ = options.track_drift ? (1.0 - lambda) * (1.0 - lambda) : 0.0;
  // The accepted-sample count at which the line fit's gains reach the steady ones.
  double k = 1.0;
  for (;; k += 1.0) {
    double g = 0.0, h = 0.0;
    if (options.track_drift) {
      LineFitGains(k, &g, &h);
    } else {
      g = 1.0 / (k + 1.0);
    }
    if (g <= alpha_ && h <= beta_) {
      break;
    }
  }
  steady_count_ = k;

  sensors_.assign(static_cast<std::size_t>(ns), SensorOffset{});
  rejected_since_.assign(static_cast<std::size_t>(ns), kNaN);
  hold_until_.assign(static_cast<std::size_t>(ns), -std::numeric_limits<double>::infinity());
  Reset(initial.empty() ? std::span<const Vec6>(std::vector<Vec6>(ns, Vec6::Zero())) : initial,
        trusted);
}

void OffsetTracker::Reset(std::span<const Vec6> offsets, bool trusted) {
  if (offsets.size() != sensors_.size()) {
    throw EstimatorError("offset tracking: got " + std::to_string(offsets.size()) +
                         " offsets, expected one per sensor (" +
                         std::to_string(sensors_.size()) + ")");
  }
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    if (!offsets[k].allFinite()) {
      throw EstimatorError("offset tracking: sensor #" + std::to_string(k) +
                           " has a non-finite offset");
    }
    SensorOffset& s = sensors_[k];
    s = SensorOffset{};
    s.offset = offsets[k];
    s.accepted = trusted ? steady_count_ : 0.0;
    s.status = (leaf_[k] == kNone || supported_[k]) ? OffsetStatus::kUnobservable
                                                     : OffsetStatus::kTracking;
    rejected_since_[k] = kNaN;
    hold_until_[k] = -std::numeric_limits<double>::infinity();
  }
  frozen_ = false;
  started_ = false;
}

void OffsetTracker::Freeze(bool frozen) {
  frozen_ = frozen;
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    SensorOffset& s = sensors_[k];
    if (frozen) {
      s.status = OffsetStatus::kFrozen;
    } else {
      s.status = (leaf_[k] == kNone || supported_[k]) ? OffsetStatus::kUnobservable
                                                       : OffsetStatus::kTracking;
    }
  }
  started_ = false;  // no drift extrapolation across the frozen interval
}

void OffsetTracker::Gains(double accepted, double* g, double* h) const {
  if (options_.track_drift) {
    LineFitGains(accepted, g, h);
  } else {
    *g = 1.0 / (accepted + 1.0);
    *h = 0.0;
  }
  *g = std::max(*g, alpha_);
  *h = options_.track_drift ? std::max(*h, beta_) : 0.0;
}

void OffsetTracker::Update(double t, Estimator* estimator) {
  if (frozen_) {
    return;
  }
  const double dt = started_ ? std::max(0.0, t - last_t_) : 0.0;
  last_t_ = t;
  started_ = true;
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    const auto k = static_cast<int>(i);
    SensorOffset& s = sensors_[i];
    // The offset the estimator subtracted in this sample.
    const Vec6 used = s.offset;
    s.offset += s.drift * dt;  // predicted to t
    s.test = 0.0;
    Vec6 z;
    if (leaf_[i] != kNone && !supported_[i] &&
        estimator->OffsetInnovation(leaf_[i], k, &z)) {
      // z was measured against `used`; against the prediction it is z - (offset - used).
      UpdateSensor(k, t, z - (s.offset - used));
    }
    (void)estimator->SetOffset(k, s.offset);
  }
}

void OffsetTracker::UpdateSensor(int k, double t, const Vec6& r) {
  const auto i = static_cast<std::size_t>(k);
  SensorOffset& s = sensors_[i];
  double g = 0.0, h = 0.0;
  Gains(s.accepted, &g, &h);
  // Chi-square of the innovation: per axis variance R + P, P = R g / (1 - g) (exact for the
  // running mean; an approximation for the line fit). g = 1: no estimate yet, always accept.
  double chi2 = 0.0;
  if (g < 1.0) {
    for (int a = 0; a < 6; ++a) {
      chi2 += r[a] * r[a] * (1.0 - g) / noise_var_[a];
    }
  }
  s.test = chi2;
  if (chi2 > options_.contact_threshold) {
    s.contact = true;
    hold_until_[i] = t + options_.hold_after_contact;
    if (std::isnan(rejected_since_[i])) {
      rejected_since_[i] = t;
    }
    if (t - rejected_since_[i] >= options_.unobservable_after) {
      s.status = OffsetStatus::kUnobservable;
    }
    return;
  }
  s.contact = false;
  rejected_since_[i] = kNaN;
  if (t < hold_until_[i]) {
    return;
  }
  s.status = OffsetStatus::kTracking;
  s.offset += g * r;
  s.drift += (h / period_) * r;
  s.accepted = std::min(s.accepted + 1.0, steady_count_);
}

}  // namespace wbe::core
