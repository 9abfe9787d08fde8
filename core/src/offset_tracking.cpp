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
  CheckPositive(options.discard_before_contact, "discard_before_contact", true);
  if (options.discard_before_contact > 10000.0 * sample_period) {
    throw EstimatorError("offset tracking: discard_before_contact (" +
                         std::to_string(options.discard_before_contact) +
                         " s) must be at most 10000 sample periods");
  }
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

  // Room for twice the samples of the span at the nominal period (a full ring applies its
  // oldest early).
  pending_capacity_ =
      2 + 2 * static_cast<int>(std::ceil(options.discard_before_contact / sample_period));
  pending_t_.assign(static_cast<std::size_t>(ns * pending_capacity_), 0.0);
  pending_m_.assign(static_cast<std::size_t>(ns * pending_capacity_), Vec6::Zero());
  pending_head_.assign(static_cast<std::size_t>(ns), 0);
  pending_count_.assign(static_cast<std::size_t>(ns), 0);
  filter_offset_.assign(static_cast<std::size_t>(ns), Vec6::Zero());
  filter_time_.assign(static_cast<std::size_t>(ns), 0.0);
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

Vec6 OffsetTracker::Predicted(int k, double t) const {
  const auto i = static_cast<std::size_t>(k);
  return filter_offset_[i] + sensors_[i].drift * std::max(0.0, t - filter_time_[i]);
}

double OffsetTracker::PredictionVariance(double accepted, double horizon) const {
  // The least-squares fit of n equally spaced samples of variance R: the mean has variance
  // R / n; the line (offset at the last sample o, drift d) has P_oo = 2 (2n - 1) / (n (n + 1)),
  // P_od T = 6 / (n (n + 1)), P_dd T^2 = 12 / (n (n^2 - 1)) (times R), so its prediction m
  // periods ahead has P_oo + 2 m P_od T + m^2 P_dd T^2. Beyond the steady count the fading
  // memory keeps about the steady count's samples (accepted is capped there).
  const double n = accepted;
  if (!options_.track_drift) {
    return n < 1.0 ? std::numeric_limits<double>::infinity() : 1.0 / n;
  }
  if (n < 2.0) {
    return std::numeric_limits<double>::infinity();
  }
  const double m = std::max(0.0, horizon) / period_;
  return 2.0 * (2.0 * n - 1.0) / (n * (n + 1.0)) + 12.0 * m / (n * (n + 1.0)) +
         12.0 * m * m / (n * (n * n - 1.0));
}

void OffsetTracker::Update(double t, Estimator* estimator) {
  if (frozen_) {
    return;
  }
  if (!started_) {
    // The first sample (or the first after a freeze or a reset): the filter starts from the
    // offsets as they are, at t, with nothing queued (no drift extrapolated over a gap).
    for (std::size_t i = 0; i < sensors_.size(); ++i) {
      filter_offset_[i] = sensors_[i].offset;
      filter_time_[i] = t;
      pending_count_[i] = 0;
    }
  }
  last_t_ = t;
  started_ = true;
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    const auto k = static_cast<int>(i);
    SensorOffset& s = sensors_[i];
    // The offset the estimator subtracted in this sample.
    const Vec6 used = s.offset;
    s.test = 0.0;
    Vec6 z;
    if (leaf_[i] != kNone && !supported_[i] &&
        estimator->OffsetInnovation(leaf_[i], k, &z)) {
      // z was measured against `used`: used + z is the offset observed (+ noise, + contact).
      UpdateSensor(k, t, used + z);
    }
    s.offset = Predicted(k, t);
    (void)estimator->SetOffset(k, s.offset);
  }
}

void OffsetTracker::Apply(int k, double t_m, const Vec6& m) {
  const auto i = static_cast<std::size_t>(k);
  SensorOffset& s = sensors_[i];
  const Vec6 predicted = Predicted(k, t_m);
  const Vec6 e = m - predicted;
  double g = 0.0, h = 0.0;
  Gains(s.accepted, &g, &h);
  filter_offset_[i] = predicted + g * e;
  filter_time_[i] = std::max(filter_time_[i], t_m);
  s.drift += (h / period_) * e;
  s.accepted = std::min(s.accepted + 1.0, steady_count_);
}

void OffsetTracker::UpdateSensor(int k, double t, const Vec6& m) {
  const auto i = static_cast<std::size_t>(k);
  SensorOffset& s = sensors_[i];
  const Vec6 r = m - Predicted(k, t);
  // Chi-square of the innovation: per axis variance R (1 + f), f R the variance of the
  // prediction (PredictionVariance). No estimate yet (f infinite): always accept.
  const double f = PredictionVariance(s.accepted, t - filter_time_[i]);
  double chi2 = 0.0;
  if (std::isfinite(f)) {
    for (int a = 0; a < 6; ++a) {
      chi2 += r[a] * r[a] / (noise_var_[a] * (1.0 + f));
    }
  }
  s.test = chi2;
  if (chi2 > options_.contact_threshold) {
    s.contact = true;
    pending_count_[i] = 0;  // the span before the contact is its rising edge: never learnt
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
  if (s.accepted < options_.discard_before_contact / period_ && pending_count_[i] == 0) {
    // Warming up (fewer accepted samples than the span holds): the test accepts nearly
    // anything yet, and a queue would only delay the first estimate; applied at once.
    Apply(k, t, m);
    return;
  }
  const int base = k * pending_capacity_;
  if (pending_count_[i] == pending_capacity_) {  // full (samples faster than nominal)
    const int slot = base + pending_head_[i];
    Apply(k, pending_t_[static_cast<std::size_t>(slot)], pending_m_[static_cast<std::size_t>(slot)]);
    pending_head_[i] = (pending_head_[i] + 1) % pending_capacity_;
    --pending_count_[i];
  }
  const int tail = base + (pending_head_[i] + pending_count_[i]) % pending_capacity_;
  pending_t_[static_cast<std::size_t>(tail)] = t;
  pending_m_[static_cast<std::size_t>(tail)] = m;
  ++pending_count_[i];
  // Apply what has been clear of contacts for discard_before_contact.
  while (pending_count_[i] > 0) {
    const auto slot = static_cast<std::size_t>(base + pending_head_[i]);
    if (pending_t_[slot] > t - options_.discard_before_contact) {
      break;
    }
    Apply(k, pending_t_[slot], pending_m_[slot]);
    pending_head_[i] = (pending_head_[i] + 1) % pending_capacity_;
    --pending_count_[i];
  }
}

}  // namespace wbe::core
