// The estimator's side of online offset tracking (offset_tracking.hpp): a sensor's innovation
// against the contact-free balance of the sub-model it alone bounds, and a cycle-safe offset
// setter (docs/offset_tracking.md).

#include <cmath>

#include "estimator_impl.hpp"

namespace wbe::core {

bool Estimator::OffsetInnovation(SubModelIndex s, SensorIndex k, Vec6* z) const {
  const Impl& m = *impl_;
  if (s < 0 || s >= m.nsub || k < 0 || k >= m.nsensors) {
    return false;
  }
  const Impl::SubModelPlan& plan = m.plans[s];
  if (plan.sensors.size() != 1 || plan.sensors[0].sensor != k ||
      m.health[k] != SensorHealth::kOk) {
    return false;
  }
  // Contact-free, the sub-model's need H_s is what the sensor transmits: H_s = sign * W_true.
  // The residual is r = H_s - sign * W, so W - W_pred = -sign * r (base origin and coordinates).
  const Vec6 w = -plan.sensors[0].sign * m.SubModelResidual(plan);
  const Impl::SensorPlan& sp = m.sensor_plans[k];
  *z = sp.X_body_meas.ForceToChild(m.data.X_base_body[sp.meas_body].ForceToChild(w));
  return true;
}

bool Estimator::SetOffset(SensorIndex k, const Vec6& offset) {
  if (k < 0 || static_cast<std::size_t>(k) >= options_.ft.size()) {
    return false;
  }
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(offset[i])) {
      return false;
    }
  }
  options_.ft[k].offset = offset;
  return true;
}

}  // namespace wbe::core
