#include "wbe/core/control_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

namespace wbe::core {

namespace {

/// Gravity for the constructor of GravityCompensation; every Compute passes its own.
const Vec3 kUprightGravity(0.0, 0.0, -9.81);

}  // namespace

ControlCycle::ControlCycle(const Model& model, std::vector<LimbSpec> limbs,
                           ParamsFactory factory, const ControllerGains& gains,
                           std::string no_factory_reason)
    : model_(&model),
      limbs_(std::move(limbs)),
      factory_(std::move(factory)),
      gains_(gains),
      gravity_(model, kUprightGravity),
      g_(VecX::Zero(model.nq())),
      hold_(VecX::Zero(model.nq())) {
  const std::size_t n = limbs_.size();
  ctl_.resize(n);
  mode_.assign(n, ControlMode::kOff);
  unavailable_.assign(n, {});
  motor_to_joint_.resize(n);
  u_motor_.resize(n);
  u_joint_.resize(n);
  kept_motor_.resize(n);
  kept_joint_.resize(n);
  for (std::size_t l = 0; l < n; ++l) {
    const auto size = static_cast<Eigen::Index>(limbs_[l].joints.size());
    u_joint_[l] = VecX::Zero(size);
    u_motor_[l] = VecX::Zero(size);
    kept_joint_[l] = VecX::Zero(size);
    kept_motor_[l] = VecX::Zero(size);
    if (!factory_) {
      unavailable_[l] =
          no_factory_reason.empty() ? "no controller configuration" : no_factory_reason;
      continue;
    }
    try {
      ctl_[l] =
          std::make_unique<LimbController>(model, factory_(l, ReferenceStiffness(gains_, {})));
      motor_to_joint_[l] = ctl_[l]->params().T.transpose();
    } catch (const std::exception& error) {
      ctl_[l].reset();
      unavailable_[l] = error.what();
    }
  }
}

int ControlCycle::FindLimb(const std::string& name) const {
  for (std::size_t l = 0; l < limbs_.size(); ++l) {
    if (limbs_[l].name == name) {
      return static_cast<int>(l);
    }
  }
  return -1;
}

bool ControlCycle::active(std::size_t l) const {
  return ctl_[l] && mode_[l] != ControlMode::kOff;
}

CommandReply ControlCycle::SetOff(std::size_t l) {
  if (ctl_[l]) {
    (void)ctl_[l]->SetOff();
  }
  mode_[l] = ControlMode::kOff;
  u_joint_[l].setZero();
  u_motor_[l].setZero();
  kept_joint_[l].setZero();
  kept_motor_[l].setZero();
  return {};
}

CommandReply ControlCycle::SetTorque(std::size_t l, std::span<const double> tau_desired) {
  return Rebuild(l, ReferenceStiffness(gains_, {}), ControlMode::kTorque, tau_desired, {});
}

CommandReply ControlCycle::SetImpedance(std::size_t l, std::span<const double> stiffness,
                                        std::span<const double> q_desired) {
  return Rebuild(l, ReferenceStiffness(gains_, stiffness), ControlMode::kImpedance, stiffness,
                 q_desired);
}

CommandReply ControlCycle::Rebuild(std::size_t l, double kd_ref, ControlMode mode,
                                   std::span<const double> a, std::span<const double> b) {
  const std::string& name = limbs_[l].name;
  if (!ctl_[l]) {
    return {false, "limb '" + name + "': control mode '" + std::string(ToString(mode)) +
                       "' is not available, the limb has no controller (" + unavailable_[l] +
                       "); only 'off'"};
  }
  std::unique_ptr<LimbController> candidate;
  CommandReply result;
  try {
    candidate = std::make_unique<LimbController>(*model_, factory_(l, kd_ref));
    result = mode == ControlMode::kTorque ? candidate->SetTorque(a) : candidate->SetImpedance(a, b);
  } catch (const std::exception& error) {
    result = {false, error.what()};
  }
  if (!result.accepted) {
    // LimbController's messages name the limb and the joint (a setup error may not), and end
    // with the candidate's own mode (always off): the caller says the limb's instead.
    std::string message = result.message;
    if (const std::size_t cut = message.find("; mode stays "); cut != std::string::npos) {
      message.resize(cut);
    }
    if (message.find(name) == std::string::npos) {
      message = "limb '" + name + "': " + message;
    }
    return {false, message};
  }
  ctl_[l] = std::move(candidate);
  motor_to_joint_[l] = ctl_[l]->params().T.transpose();
  mode_[l] = mode;
  return {};
}

ControlCycle::Fault ControlCycle::Compute(const Eigen::Ref<const VecX>& q,
                                          const Eigen::Ref<const VecX>& tau_ext,
                                          const Vec3& gravity_base, bool zero) {
  Fault fault;
  bool any = false;
  for (std::size_t l = 0; l < limbs_.size(); ++l) {
    if (zero || !active(l)) {
      u_joint_[l].setZero();
      u_motor_[l].setZero();
    } else {
      any = true;
    }
  }
  if (!any) {
    return fault;
  }
  const Status g_status = gravity_.Compute(q, gravity_base, g_);
  const bool have_g = g_status == Status::kOk;
  if (have_g) {
    hold_.noalias() = g_ - tau_ext;
  } else {
    fault = {-1, g_status};
  }
  for (std::size_t l = 0; l < limbs_.size(); ++l) {
    if (!active(l)) {
      continue;
    }
    const Status status =
        have_g ? ctl_[l]->Update(q, tau_ext, hold_, u_motor_[l]) : Status::kNonFinite;
    if (status != Status::kOk) {
      u_joint_[l].setZero();
      u_motor_[l].setZero();
      if (have_g && fault.status == Status::kOk) {
        fault = {static_cast<int>(l), status};
      }
      continue;
    }
    u_joint_[l].noalias() = motor_to_joint_[l] * u_motor_[l];
  }
  return fault;
}

void ControlCycle::SetGuard(const SetpointGuardOptions& options) {
  guard_ = SetpointGuard(options);
}

ControlCycle::Fault ControlCycle::Sample(double now, bool valid, const Eigen::Ref<const VecX>& q,
                                         const Eigen::Ref<const VecX>& tau_ext,
                                         const Vec3& gravity_base) {
  guard_.Sample(now, valid);
  zeroed_ = false;
  // An unusable estimate never makes setpoints, even within the jitter allowance: the kept ones.
  if (!valid || guard_.state() != SetpointState::kControl) {
    ApplyGuard();
    return {};
  }
  const Fault fault = Compute(q, tau_ext, gravity_base, false);
  for (std::size_t l = 0; l < limbs_.size(); ++l) {
    kept_joint_[l] = u_joint_[l];
    kept_motor_[l] = u_motor_[l];
  }
  return fault;
}

bool ControlCycle::Tick(double now) {
  if (!guard_.Tick(now)) {
    return false;
  }
  ApplyGuard();
  return true;
}

void ControlCycle::ZeroGuard() {
  guard_.Zero();
  ApplyGuard();
}

void ControlCycle::ZeroOutputs() {
  for (std::size_t l = 0; l < limbs_.size(); ++l) {
    u_joint_[l].setZero();
    u_motor_[l].setZero();
  }
  zeroed_ = true;
}

void ControlCycle::ApplyGuard() {
  const double scale = guard_.scale();
  for (std::size_t l = 0; l < limbs_.size(); ++l) {
    if (active(l) && scale > 0.0) {
      u_joint_[l] = scale * kept_joint_[l];
      u_motor_[l] = scale * kept_motor_[l];
    } else {
      u_joint_[l].setZero();
      u_motor_[l].setZero();
    }
  }
  zeroed_ = false;
}

}  // namespace wbe::core
