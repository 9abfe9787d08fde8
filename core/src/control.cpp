#include "wbe/core/control.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include <Eigen/LU>
#include <Eigen/SVD>

namespace wbe::core {

namespace {

std::string Fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// FirstOrderLowPass: C(s) = k w / (s + w) with s -> K (z - 1) / (z + 1), K = w / tan(w T / 2)
// (Tustin pre-warped at w), so H(z) = k w (1 + z^-1) / ((K + w) + (w - K) z^-1).

FirstOrderLowPass::FirstOrderLowPass(double cutoff_hz, double gain, double sample_period)
    : cutoff_hz_(cutoff_hz), gain_(gain), period_(sample_period) {
  if (!(std::isfinite(sample_period) && sample_period > 0.0)) {
    throw ControlError("low-pass: sample period must be positive and finite, got " +
                       Fmt(sample_period));
  }
  if (!(std::isfinite(cutoff_hz) && cutoff_hz > 0.0 && cutoff_hz < 0.5 / sample_period)) {
    throw ControlError("low-pass: cutoff must be in (0, " + Fmt(0.5 / sample_period) +
                       ") Hz (below Nyquist), got " + Fmt(cutoff_hz));
  }
  if (!std::isfinite(gain)) {
    throw ControlError("low-pass: gain must be finite, got " + Fmt(gain));
  }
  const double w = 2.0 * std::numbers::pi * cutoff_hz;
  const double K = w / std::tan(0.5 * w * sample_period);
  b0_ = gain * w / (K + w);
  b1_ = b0_;
  a1_ = (w - K) / (K + w);
}

std::complex<double> FirstOrderLowPass::Response(double f_hz) const {
  const std::complex<double> z_inv = std::polar(1.0, -2.0 * std::numbers::pi * f_hz * period_);
  return (b0_ + b1_ * z_inv) / (1.0 + a1_ * z_inv);
}

std::complex<double> FirstOrderLowPass::ContinuousResponse(double f_hz) const {
  const double w = 2.0 * std::numbers::pi * cutoff_hz_;
  return gain_ * w / std::complex<double>(w, 2.0 * std::numbers::pi * f_hz);
}

// ---------------------------------------------------------------------------------------------

// ToString(ControlMode): core/src/wire_names.cpp.

LimbController::LimbController(const Model& model, LimbControlParams params)
    : model_(&model), params_(std::move(params)) {
  const std::string where = "controller for limb '" + params_.name + "': ";
  n_ = static_cast<int>(params_.joints.size());
  if (n_ == 0) {
    throw ControlError(where + "no joints");
  }
  for (const std::string& name : params_.joints) {
    const auto j = model.FindJoint(name);
    if (!j) {
      throw ControlError(where + "model '" + model.robot_name() + "' has no moving joint '" +
                         name + "'");
    }
    for (JointIndex other : joints_) {
      if (other == *j) {
        throw ControlError(where + "joint '" + name + "' listed twice");
      }
    }
    joints_.push_back(*j);
  }
  auto check_vec = [&](const VecX& v, const char* field, bool allow_zero) {
    if (v.size() != n_) {
      throw ControlError(where + field + ": expected " + std::to_string(n_) + " values (one per " +
                         "motor), got " + std::to_string(v.size()));
    }
    for (int i = 0; i < n_; ++i) {
      if (!std::isfinite(v[i]) || v[i] < 0.0 || (!allow_zero && v[i] == 0.0)) {
        throw ControlError(where + field + "[" + std::to_string(i) + "] must be finite and " +
                           (allow_zero ? ">= 0" : "> 0") + ", got " + Fmt(v[i]));
      }
    }
  };
  if (params_.kp.rows() != n_ || params_.kp.cols() != n_ || !params_.kp.allFinite()) {
    throw ControlError(where + "kp: expected a finite " + std::to_string(n_) + " x " +
                       std::to_string(n_) + " matrix, got " + std::to_string(params_.kp.rows()) +
                       " x " + std::to_string(params_.kp.cols()));
  }
  check_vec(params_.volts_per_newton_metre, "volts_per_newton_metre", false);
  check_vec(params_.voltage_limit, "voltage_limit", false);
  if (params_.T.rows() != n_ || params_.T.cols() != n_) {
    throw ControlError(where + "T: expected " + std::to_string(n_) + " x " + std::to_string(n_) +
                       ", got " + std::to_string(params_.T.rows()) + " x " +
                       std::to_string(params_.T.cols()));
  }
  if (!params_.T.allFinite()) {
    throw ControlError(where + "T holds a non-finite entry");
  }
  const Eigen::JacobiSVD<MatX> svd(params_.T);
  const double smax = svd.singularValues()(0);
  const double smin = svd.singularValues()(n_ - 1);
  if (!(smin > 1e-9 * smax)) {
    throw ControlError(where + "T is singular (condition number " +
                       Fmt(smin > 0.0 ? smax / smin : INFINITY) + ")");
  }
  T_inv_t_ = params_.T.inverse().transpose();
  if (params_.motors.empty()) {
    for (int i = 0; i < n_; ++i) {
      params_.motors.push_back(params_.name + "_m" + std::to_string(i));
    }
  } else if (static_cast<int>(params_.motors.size()) != n_) {
    throw ControlError(where + "motors: expected " + std::to_string(n_) + " names, got " +
                       std::to_string(params_.motors.size()));
  }
  if (!(std::isfinite(params_.max_stiffness) && params_.max_stiffness >= 0.0) ||
      !(std::isfinite(params_.max_torque) && params_.max_torque >= 0.0)) {
    throw ControlError(where + "max_stiffness and max_torque must be finite and >= 0");
  }
  if (params_.lowpass_hz != 0.0) {
    try {
      for (int i = 0; i < n_; ++i) {
        filters_.emplace_back(params_.lowpass_hz, 1.0, params_.sample_period);
      }
    } catch (const ControlError& e) {
      throw ControlError(where + "lowpass_hz: " + e.what());
    }
  } else if (!(std::isfinite(params_.sample_period) && params_.sample_period > 0.0)) {
    throw ControlError(where + "sample_period must be positive");
  }
  tau_cmd_ = VecX::Zero(n_);
  kd_ = VecX::Zero(n_);
  qd_ = VecX::Zero(n_);
  tau_d_ = VecX::Zero(n_);
  error_ = VecX::Zero(n_);
  error_m_ = VecX::Zero(n_);
  gain_out_ = VecX::Zero(n_);
  ff_ = VecX::Zero(n_);
  ff_m_ = VecX::Zero(n_);
}

void LimbController::ResetFilters() {
  for (FirstOrderLowPass& f : filters_) {
    f.Reset(0.0);
  }
}

std::string LimbController::MapJoints(std::span<const std::string> joints, std::size_t count,
                                      std::vector<int>* local) const {
  const std::string where = "limb '" + params_.name + "': ";
  local->clear();
  if (joints.empty()) {
    if (count != static_cast<std::size_t>(n_)) {
      return where + "expected " + std::to_string(n_) + " values (one per joint), got " +
             std::to_string(count);
    }
    for (int i = 0; i < n_; ++i) {
      local->push_back(i);
    }
    return {};
  }
  if (joints.size() != count) {
    return where + std::to_string(joints.size()) + " joints named but " + std::to_string(count) +
           " values given";
  }
  for (const std::string& name : joints) {
    int found = -1;
    for (int i = 0; i < n_; ++i) {
      if (params_.joints[i] == name) {
        found = i;
      }
    }
    if (found < 0) {
      std::string known;
      for (const std::string& j : params_.joints) {
        known += (known.empty() ? "" : ", ") + j;
      }
      return where + "unknown joint '" + name + "' (joints: " + known + ")";
    }
    for (int i : *local) {
      if (i == found) {
        return where + "joint '" + name + "' given twice";
      }
    }
    local->push_back(found);
  }
  return {};
}

CommandReply LimbController::SetOff() {
  mode_ = ControlMode::kOff;
  ResetFilters();
  return {};
}

CommandReply LimbController::SetTorque(std::span<const double> tau_desired,
                                       std::span<const std::string> joints) {
  std::vector<int> local;
  std::string error = MapJoints(joints, tau_desired.size(), &local);
  for (std::size_t k = 0; error.empty() && k < local.size(); ++k) {
    const double v = tau_desired[k];
    if (!std::isfinite(v) || std::abs(v) > params_.max_torque) {
      error = "limb '" + params_.name + "': joint '" + params_.joints[local[k]] +
              "': desired torque must be finite and within +-" + Fmt(params_.max_torque) +
              " N m, got " + Fmt(v);
    }
  }
  if (!error.empty()) {
    return {false, error + "; mode stays " + std::string(ToString(mode_))};
  }
  tau_cmd_.setZero();
  for (std::size_t k = 0; k < local.size(); ++k) {
    tau_cmd_[local[k]] = tau_desired[k];
  }
  if (mode_ != ControlMode::kTorque) {
    ResetFilters();
  }
  mode_ = ControlMode::kTorque;
  return {};
}

CommandReply LimbController::SetImpedance(std::span<const double> stiffness,
                                          std::span<const double> q_desired,
                                          std::span<const std::string> joints) {
  std::vector<int> local;
  std::string error;
  if (stiffness.size() != q_desired.size()) {
    error = "limb '" + params_.name + "': " + std::to_string(stiffness.size()) +
            " stiffnesses but " + std::to_string(q_desired.size()) + " desired positions";
  } else {
    error = MapJoints(joints, stiffness.size(), &local);
  }
  for (std::size_t k = 0; error.empty() && k < local.size(); ++k) {
    const std::string& name = params_.joints[local[k]];
    const Joint& joint = model_->joints()[joints_[local[k]]];
    const double kd = stiffness[k];
    const double qd = q_desired[k];
    if (!std::isfinite(kd) || kd < 0.0 || kd > params_.max_stiffness) {
      error = "limb '" + params_.name + "': joint '" + name +
              "': stiffness must be finite and in [0, " + Fmt(params_.max_stiffness) +
              "] N m/rad, got " + Fmt(kd);
    } else if (!std::isfinite(qd)) {
      error = "limb '" + params_.name + "': joint '" + name + "': desired position must be " +
              "finite, got " + Fmt(qd);
    } else if (joint.has_position_limits && (qd < joint.lower || qd > joint.upper)) {
      error = "limb '" + params_.name + "': joint '" + name + "': desired position " + Fmt(qd) +
              " rad is outside the joint's limits [" + Fmt(joint.lower) + ", " +
              Fmt(joint.upper) + "] rad";
    }
  }
  if (!error.empty()) {
    return {false, error + "; mode stays " + std::string(ToString(mode_))};
  }
  kd_.setZero();
  qd_.setZero();
  for (std::size_t k = 0; k < local.size(); ++k) {
    kd_[local[k]] = stiffness[k];
    qd_[local[k]] = q_desired[k];
  }
  if (mode_ != ControlMode::kImpedance) {
    ResetFilters();
  }
  mode_ = ControlMode::kImpedance;
  return {};
}

Status LimbController::Update(const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& tau_ext,
                              const Eigen::Ref<const VecX>& tau_feedforward,
                              Eigen::Ref<VecX> voltage) {
  const int nq = model_->nq();
  saturated_ = false;
  if (voltage.size() != n_) {
    return Status::kBadSize;
  }
  voltage.setZero();
  if (q.size() != nq || tau_ext.size() != nq ||
      (tau_feedforward.size() != 0 && tau_feedforward.size() != nq)) {
    return Status::kBadSize;
  }
  for (int i = 0; i < n_; ++i) {
    const JointIndex j = joints_[i];
    if (!std::isfinite(q[j]) || !std::isfinite(tau_ext[j]) ||
        (tau_feedforward.size() != 0 && !std::isfinite(tau_feedforward[j]))) {
      return Status::kNonFinite;
    }
  }
  if (mode_ == ControlMode::kOff) {
    tau_d_.setZero();
    return Status::kOk;
  }
  for (int i = 0; i < n_; ++i) {
    const JointIndex j = joints_[i];
    tau_d_[i] = mode_ == ControlMode::kTorque ? tau_cmd_[i] : kd_[i] * (q[j] - qd_[i]);
    error_[i] = tau_ext[j] - tau_d_[i];
    ff_[i] = tau_feedforward.size() != 0 ? tau_feedforward[j] : 0.0;
  }
  error_m_.noalias() = T_inv_t_ * error_;  // eq. (2): joint torques to motor torques
  ff_m_.noalias() = T_inv_t_ * ff_;
  gain_out_.noalias() = params_.kp * error_m_;
  for (int i = 0; i < n_; ++i) {
    double y = gain_out_[i];
    if (!filters_.empty()) {
      y = filters_[i].Step(y);
    }
    double u = params_.volts_per_newton_metre[i] * (y + ff_m_[i]);
    const double limit = params_.voltage_limit[i];
    if (u > limit) {
      u = limit;
      saturated_ = true;
    } else if (u < -limit) {
      u = -limit;
      saturated_ = true;
    }
    voltage[i] = u;
  }
  return Status::kOk;
}

GravityCompensation::GravityCompensation(const Model& model, const Vec3& gravity_base)
    : model_(&model),
      data_(model),
      zero_(VecX::Zero(model.nq())),
      base_(BaseMotion::Fixed(gravity_base)) {}

Status GravityCompensation::Compute(const Eigen::Ref<const VecX>& q, Eigen::Ref<VecX> tau) {
  return Rnea(*model_, &data_, q, zero_, zero_, base_, {}, tau);
}

Status GravityCompensation::Compute(const Eigen::Ref<const VecX>& q, const Vec3& gravity_base,
                                    Eigen::Ref<VecX> tau) {
  if (!gravity_base.allFinite()) {
    return Status::kNonFinite;
  }
  sample_base_ = BaseMotion::Fixed(gravity_base);
  return Rnea(*model_, &data_, q, zero_, zero_, sample_base_, {}, tau);
}

}  // namespace wbe::core
