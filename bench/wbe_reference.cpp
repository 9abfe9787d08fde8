#include "wbe_reference.hpp"

#include <map>
#include <stdexcept>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"

namespace wbe::bench {
namespace {

void Check(core::Status status, const char* call) {
  if (status != core::Status::kOk) {
    throw std::runtime_error(std::string("wbe reference: ") + call + " returned " +
                             std::string(core::ToString(status)));
  }
}

}  // namespace

WbeReference ComputeWbeReference(const std::string& urdf, bool floating) {
  core::ModelOptions options;
  options.sensors = std::vector<std::string>{};
  const core::Model model = core::Model::FromUrdfFile(urdf, options);
  core::Data data(model);
  const int nq = model.nq();

  WbeReference ref;
  ref.urdf = urdf;
  ref.floating = floating;
  ref.nbodies = model.nbodies();
  ref.nq = nq;
  std::vector<JointRange> ranges;
  for (const core::Joint& joint : model.joints()) {
    ranges.push_back({joint.name, joint.has_position_limits ? joint.lower : 0.0,
                      joint.has_position_limits ? joint.upper : 0.0});
  }
  const std::map<std::string, JointInput> inputs = MakeJointInputs(ranges);
  core::VecX q(nq);
  core::VecX dq(nq);
  core::VecX ddq(nq);
  for (int j = 0; j < nq; ++j) {
    const JointInput& in = inputs.at(ranges[j].name);
    q[j] = in.q;
    dq[j] = in.dq;
    ddq[j] = in.ddq;
    ref.joints.push_back({ranges[j], in, 0.0, {}});
  }

  core::BaseMotion motion = core::BaseMotion::Fixed(core::Vec3(0.0, 0.0, -kGravity));
  if (floating) {
    ref.base = MakeBaseInput();
    const std::array<double, 3> proper = ref.base.ProperAcceleration();
    motion.proper_acceleration = core::Vec3(proper[0], proper[1], proper[2]);
    const auto& w = ref.base.angular_velocity;
    const auto& dw = ref.base.angular_acceleration;
    motion.angular_velocity = core::Vec3(w[0], w[1], w[2]);
    motion.angular_acceleration = core::Vec3(dw[0], dw[1], dw[2]);
  }

  core::VecX tau(nq);
  Check(core::Rnea(model, &data, q, dq, ddq, motion, {}, tau), "Rnea");
  for (int j = 0; j < nq; ++j) {
    ref.joints[j].tau = tau[j];
  }
  for (int i = 0; i < 6; ++i) {
    ref.base_wrench[i] = data.base_wrench[i];
  }

  Check(core::ForwardKinematics(model, &data, q), "ForwardKinematics");
  const core::FrameIndex frame = model.FrameIndexOf(kJacobianFrame);
  const core::Transform X_base_frame = core::FramePose(model, data, frame);
  for (int r = 0; r < 3; ++r) {
    ref.p_base_frame[r] = X_base_frame.p[r];
    for (int c = 0; c < 3; ++c) {
      ref.R_base_frame[3 * r + c] = X_base_frame.R(r, c);
    }
  }
  core::Mat6X J = core::Mat6X::Zero(6, nq);
  Check(core::FrameJacobian(model, data, frame, core::JacobianFrame::kLocal, J), "FrameJacobian");
  for (int j = 0; j < nq; ++j) {
    for (int i = 0; i < 6; ++i) {
      ref.joints[j].jacobian[i] = J(i, j);
    }
  }

  const int n = 6 + nq;
  core::MatX M = core::MatX::Zero(n, n);
  Check(core::Crba(model, &data, q, M), "Crba");
  ref.mass_matrix.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      ref.mass_matrix[static_cast<std::size_t>(r) * n + c] = M(r, c);
    }
  }
  return ref;
}

}  // namespace wbe::bench
