#include "wbe/core/cycle.hpp"

#include <algorithm>
#include <cmath>

namespace wbe::core {

CycleInputs::CycleInputs(const Model& model, const EstimatorOptions& options)
    : nq_(model.nq()),
      stale_after_(options.stale_after),
      estimate_derivatives_(options.derivatives == DerivativeSource::kEstimate),
      dq_previous_(VecX::Zero(model.nq())) {
  const std::size_t ns = model.sensors().size();
  ft_.assign(ns, Vec6::Zero());
  ft_time_.assign(ns, kNeverReceived);
  ft_temperature_.assign(ns, FtPreprocessing{}.reference_temperature);
  for (std::size_t s = 0; s < ns && s < options.ft.size(); ++s) {
    // No transport carries a temperature yet: the reference one makes the correction zero.
    ft_temperature_[s] = options.ft[s].reference_temperature;
  }
  ft_length_.assign(ns, 6);
}

void CycleInputs::PushImu(double t, const Vec3& proper_acceleration,
                          const Vec3& angular_velocity, const Vec3* angular_acceleration) {
  if (angular_acceleration != nullptr) {
    imu_angular_acc_ = *angular_acceleration;
  } else if (imu_received_ && t > imu_t_) {
    imu_angular_acc_ = (angular_velocity - imu_gyro_) / (t - imu_t_);
  } else {
    imu_angular_acc_.setZero();  // the first reading, or a source that restarted its clock
  }
  imu_acc_ = proper_acceleration;
  imu_gyro_ = angular_velocity;
  imu_t_ = t;
  imu_received_ = true;
}

void CycleInputs::PushFt(SensorIndex s, double t, const Vec6& wrench, int length) {
  const auto i = static_cast<std::size_t>(s);
  if (s < 0 || i >= ft_.size()) {
    return;
  }
  ft_[i] = wrench;
  ft_time_[i] = t;
  ft_length_[i] = length;
}

AssembledSample CycleInputs::Assemble(double t, bool ddq_carried, EstimatorInput* in) {
  in->t = t;
  if (!estimate_derivatives_ && !ddq_carried && in->ddq.size() == nq_ && in->dq.size() == nq_) {
    if (joint_previous_ && t > joint_t_) {
      in->ddq = (in->dq - dq_previous_) / (t - joint_t_);
    } else {
      in->ddq.setZero();
    }
  }
  if (in->dq.size() == nq_) {
    dq_previous_ = in->dq;
  }
  joint_t_ = t;
  joint_previous_ = true;

  in->imu.proper_acceleration = imu_acc_;
  in->imu.angular_velocity = imu_gyro_;
  in->imu.angular_acceleration = imu_angular_acc_;
  const std::size_t ns = std::min(ft_.size(), in->ft.size());
  for (std::size_t s = 0; s < ns; ++s) {
    in->ft[s] = ft_[s];
  }
  if (in->ft_time.size() == ft_time_.size()) {
    std::copy(ft_time_.begin(), ft_time_.end(), in->ft_time.begin());
  }
  if (in->ft_temperature.size() == ft_temperature_.size()) {
    std::copy(ft_temperature_.begin(), ft_temperature_.end(), in->ft_temperature.begin());
  }
  if (in->ft_length.size() == ft_length_.size()) {
    std::copy(ft_length_.begin(), ft_length_.end(), in->ft_length.begin());
  }

  AssembledSample a;
  a.imu_age = imu_received_ ? t - imu_t_ : -1.0;
  a.imu_fresh = imu_received_ && t - imu_t_ <= stale_after_;
  return a;
}

void CycleInputs::Restart(double t) {
  joint_previous_ = false;
  if (imu_received_ && imu_t_ > t) {
    imu_received_ = false;
    imu_angular_acc_.setZero();
  }
  for (std::size_t s = 0; s < ft_time_.size(); ++s) {
    if (ft_time_[s] > t) {
      ft_time_[s] = kNeverReceived;
    }
  }
}

void CycleInputs::Clear() {
  joint_previous_ = false;
  dq_previous_.setZero();
  imu_received_ = false;
  imu_t_ = 0.0;
  imu_acc_.setZero();
  imu_gyro_.setZero();
  imu_angular_acc_.setZero();
  for (std::size_t s = 0; s < ft_.size(); ++s) {
    ft_[s].setZero();
    ft_time_[s] = kNeverReceived;
    ft_length_[s] = 6;
  }
}

bool FinishSample(Status status, const AssembledSample& assembled, EstimatorOutput* out) {
  if (status != Status::kOk) {
    return false;
  }
  if (!assembled.imu_fresh) {
    out->external_joint_torques.setZero();
    out->joint_torques.setZero();
    for (Vec6& w : out->contact_wrenches) {
      w.setZero();
    }
    std::fill(out->submodel_valid.begin(), out->submodel_valid.end(), false);
    std::fill(out->joint_valid.begin(), out->joint_valid.end(), false);
    for (LimbOutput& limb : out->limbs) {
      limb.joint_torques.setZero();
      limb.external_joint_torques.setZero();
      std::fill(limb.joint_valid.begin(), limb.joint_valid.end(), false);
    }
    for (LocatedContact& located : out->located) {
      located.status = LocationStatus::kNoForce;  // withheld with the rest
    }
    return false;
  }
  return std::all_of(out->sensor_health.begin(), out->sensor_health.end(),
                     [](SensorHealth h) { return h == SensorHealth::kOk; });
}

EstimationCycle::EstimationCycle(const Model& model, EstimatorOptions options)
    : estimator_(model, std::move(options)),
      inputs_(model, estimator_.options()),
      in_(estimator_.MakeInput()),
      out_(estimator_.MakeOutput()) {
  in_.dq.setZero();
  in_.ddq.setZero();
}

StepResult EstimateStep(const EstimatorInput& in, const AssembledSample& assembled,
                        Estimator* estimator, OffsetTracker* tracker, EstimatorOutput* out) {
  StepResult result;
  result.status = estimator->Estimate(in, out);
  result.valid = FinishSample(result.status, assembled, out);
  if (tracker != nullptr && result.status == Status::kOk && assembled.imu_fresh) {
    tracker->Update(in.t, estimator);  // offsets for the next sample
  }
  return result;
}

Status EstimationCycle::Run(double t, bool ddq_carried) {
  calibration_complete_ = false;
  assembled_ = inputs_.Assemble(t, ddq_carried, &in_);
  const StepResult step =
      EstimateStep(in_, assembled_, &estimator_, tracker_ ? &*tracker_ : nullptr, &out_);
  const Status status = step.status;
  valid_ = step.valid;
  if (status == Status::kOk && calibration_remaining_ > 0 && assembled_.imu_fresh) {
    (void)estimator_.AddCalibrationSample(in_);
    if (--calibration_remaining_ == 0) {
      calibration_complete_ = true;
    }
  }
  return status;
}

void EstimationCycle::Restart(double t) {
  inputs_.Restart(t);
  estimator_.ResetFilters();
}

void EstimationCycle::SetContactFrames(const std::vector<std::string>& frames) {
  estimator_.SetContactFrames(frames);
  out_ = estimator_.MakeOutput();
}

void EstimationCycle::BeginOffsetCalibration(std::uint32_t samples) {
  estimator_.BeginOffsetCalibration();
  calibration_remaining_ = std::max<std::uint32_t>(samples, 1);
  calibration_complete_ = false;
}

std::vector<Vec6> EstimationCycle::FinishOffsetCalibration() {
  calibration_remaining_ = 0;
  calibration_complete_ = false;
  std::vector<Vec6> offsets = estimator_.FinishOffsetCalibration();
  if (tracker_) {
    tracker_->Reset(offsets, /*trusted=*/true);
  }
  return offsets;
}

void EstimationCycle::EnableOffsetTracking(const OffsetTrackingOptions& options, bool trusted) {
  const std::vector<Vec6> offsets = estimator_.offsets();
  estimator_.SetOffsets(offsets);  // installs the preprocessing the tracker writes into
  tracker_.emplace(model(), options, estimator_.options().sample_period, offsets, trusted);
}

}  // namespace wbe::core
