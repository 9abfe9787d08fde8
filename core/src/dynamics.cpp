#include "wbe/core/dynamics.hpp"

#include <cmath>

namespace wbe::core {

std::string_view ToString(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kBadSize:
      return "bad size";
    case Status::kNonFinite:
      return "non-finite input";
    case Status::kBadIndex:
      return "index out of range";
    case Status::kNotComputed:
      return "a required computation has not been run";
    case Status::kIllPosed:
      return "ill-posed (rank-deficient) system";
  }
  return "?";
}

Data::Data(const Model& model)
    : X_parent_body(model.nbodies()),
      X_base_body(model.nbodies()),
      V(model.nbodies(), Vec6::Zero()),
      A(model.nbodies(), Vec6::Zero()),
      f(model.nbodies(), Vec6::Zero()),
      nq(model.nq()),
      Ic(model.nbodies()),
      S(model.nbodies(), Vec6::Zero()) {
  for (BodyIndex b = 1; b < model.nbodies(); ++b) {
    const Body& body = model.bodies()[b];
    if (body.kind == BodyJointKind::kMoving) {
      const bool prismatic = model.joints()[body.joint].type == JointType::kPrismatic;
      S[b][prismatic ? 2 : 5] = 1.0;
    }
  }
}

namespace {

bool IsPrismatic(const Model& model, const Body& body) {
  return model.joints()[body.joint].type == JointType::kPrismatic;
}

/// X_parent_body for one body at joint position qj.
inline void JointTransform(const Body& body, bool prismatic, double qj, Transform* X) {
  const Mat3& R0 = body.X_parent_joint.R;
  if (prismatic) {
    X->R = R0;
    X->p = body.X_parent_joint.p + R0.col(2) * qj;
    return;
  }
  const double c = std::cos(qj);
  const double s = std::sin(qj);
  X->R.col(0) = c * R0.col(0) + s * R0.col(1);
  X->R.col(1) = c * R0.col(1) - s * R0.col(0);
  X->R.col(2) = R0.col(2);
  X->p = body.X_parent_joint.p;
}

// Scalar kernels for the hot loops. Eigen's 2-wide SSE packets fit 3-vectors badly; written out,
// these take about a fifth off the RNEA's time (instructions: -5 %; see docs/benchmarks.md).

/// out = X^-1 in, for a twist/acceleration `in` given in the parent's coordinates.
inline void MotionToChildFast(const Transform& X, const Vec6& in, Vec6& out) {
  const double* r = X.R.data();  // column-major: r[3 * c + row]
  const double px = X.p[0], py = X.p[1], pz = X.p[2];
  const double wx = in[3], wy = in[4], wz = in[5];
  const double vx = in[0] + wy * pz - wz * py;
  const double vy = in[1] + wz * px - wx * pz;
  const double vz = in[2] + wx * py - wy * px;
  out[0] = r[0] * vx + r[1] * vy + r[2] * vz;
  out[1] = r[3] * vx + r[4] * vy + r[5] * vz;
  out[2] = r[6] * vx + r[7] * vy + r[8] * vz;
  out[3] = r[0] * wx + r[1] * wy + r[2] * wz;
  out[4] = r[3] * wx + r[4] * wy + r[5] * wz;
  out[5] = r[6] * wx + r[7] * wy + r[8] * wz;
}

/// acc += X F, for a wrench F given in the child's coordinates.
inline void AddForceToParent(const Transform& X, const Vec6& F, Vec6& acc) {
  const double* r = X.R.data();
  const double fx = r[0] * F[0] + r[3] * F[1] + r[6] * F[2];
  const double fy = r[1] * F[0] + r[4] * F[1] + r[7] * F[2];
  const double fz = r[2] * F[0] + r[5] * F[1] + r[8] * F[2];
  const double nx = r[0] * F[3] + r[3] * F[4] + r[6] * F[5];
  const double ny = r[1] * F[3] + r[4] * F[4] + r[7] * F[5];
  const double nz = r[2] * F[3] + r[5] * F[4] + r[8] * F[5];
  const double px = X.p[0], py = X.p[1], pz = X.p[2];
  acc[0] += fx;
  acc[1] += fy;
  acc[2] += fz;
  acc[3] += nx + py * fz - pz * fy;
  acc[4] += ny + pz * fx - px * fz;
  acc[5] += nz + px * fy - py * fx;
}

/// f = I A + V x* (I V): the wrench a body needs for its motion.
inline void InertialWrench(const SpatialInertia& I, const Vec6& V, const Vec6& A, Vec6& f) {
  const double m = I.mass;
  const double hx = I.h[0], hy = I.h[1], hz = I.h[2];
  const double* J = I.I.data();  // symmetric
  auto momentum = [&](const Vec6& M, double* out) {
    const double vx = M[0], vy = M[1], vz = M[2], wx = M[3], wy = M[4], wz = M[5];
    out[0] = m * vx - (hy * wz - hz * wy);
    out[1] = m * vy - (hz * wx - hx * wz);
    out[2] = m * vz - (hx * wy - hy * wx);
    out[3] = J[0] * wx + J[3] * wy + J[6] * wz + (hy * vz - hz * vy);
    out[4] = J[1] * wx + J[4] * wy + J[7] * wz + (hz * vx - hx * vz);
    out[5] = J[2] * wx + J[5] * wy + J[8] * wz + (hx * vy - hy * vx);
  };
  double ia[6];
  double iv[6];
  momentum(A, ia);
  momentum(V, iv);
  const double vx = V[0], vy = V[1], vz = V[2], wx = V[3], wy = V[4], wz = V[5];
  f[0] = ia[0] + wy * iv[2] - wz * iv[1];
  f[1] = ia[1] + wz * iv[0] - wx * iv[2];
  f[2] = ia[2] + wx * iv[1] - wy * iv[0];
  f[3] = ia[3] + wy * iv[5] - wz * iv[4] + vy * iv[2] - vz * iv[1];
  f[4] = ia[4] + wz * iv[3] - wx * iv[5] + vz * iv[0] - vx * iv[2];
  f[5] = ia[5] + wx * iv[4] - wy * iv[3] + vx * iv[1] - vy * iv[0];
}

/// X_base_child = X_base_parent * X_parent_child.
inline void Compose(const Transform& A, const Transform& B, Transform& out) {
  const double* a = A.R.data();
  const double* b = B.R.data();
  double* o = out.R.data();
  for (int c = 0; c < 3; ++c) {
    const double b0 = b[3 * c], b1 = b[3 * c + 1], b2 = b[3 * c + 2];
    o[3 * c] = a[0] * b0 + a[3] * b1 + a[6] * b2;
    o[3 * c + 1] = a[1] * b0 + a[4] * b1 + a[7] * b2;
    o[3 * c + 2] = a[2] * b0 + a[5] * b1 + a[8] * b2;
  }
  const double x = B.p[0], y = B.p[1], z = B.p[2];
  out.p[0] = a[0] * x + a[3] * y + a[6] * z + A.p[0];
  out.p[1] = a[1] * x + a[4] * y + a[7] * z + A.p[1];
  out.p[2] = a[2] * x + a[5] * y + a[8] * z + A.p[2];
}

Status PositionPass(const Model& model, Data* data, const Eigen::Ref<const VecX>& q) {
  const auto& bodies = model.bodies();
  data->X_base_body[0] = Transform::Identity();
  for (BodyIndex b = 1; b < model.nbodies(); ++b) {
    const Body& body = bodies[b];
    Transform& X = data->X_parent_body[b];
    if (body.kind == BodyJointKind::kMoving) {
      JointTransform(body, IsPrismatic(model, body), q[body.joint], &X);
    } else {
      X = body.X_parent_joint;
    }
    Compose(data->X_base_body[body.parent], X, data->X_base_body[b]);
  }
  data->kinematics_valid = true;
  return Status::kOk;
}

/// Positions, twists and proper accelerations; optionally the inertial wrenches into f.
template <bool kWithInertia>
void MotionPass(const Model& model, Data* data, const Eigen::Ref<const VecX>& q,
                const Eigen::Ref<const VecX>& dq, const Eigen::Ref<const VecX>* ddq,
                const BaseMotion& base) {
  const auto& bodies = model.bodies();
  data->X_base_body[0] = Transform::Identity();
  Vec6& V0 = data->V[0];
  V0.head<3>().setZero();
  V0.tail<3>() = base.angular_velocity;
  Vec6& A0 = data->A[0];
  A0.head<3>() = base.proper_acceleration;
  A0.tail<3>() = base.angular_acceleration;
  if constexpr (kWithInertia) {
    InertialWrench(bodies[0].inertia, V0, A0, data->f[0]);
  }
  for (BodyIndex b = 1; b < model.nbodies(); ++b) {
    const Body& body = bodies[b];
    Transform& X = data->X_parent_body[b];
    Vec6& V = data->V[b];
    Vec6& A = data->A[b];
    const BodyIndex p = body.parent;
    if (body.kind == BodyJointKind::kMoving) {
      const bool prismatic = IsPrismatic(model, body);
      const int j = body.joint;
      JointTransform(body, prismatic, q[j], &X);
      MotionToChildFast(X, data->V[p], V);
      MotionToChildFast(X, data->A[p], A);
      const int axis = prismatic ? 2 : 5;
      // A += S ddq + V x (S dq), with S the unit vector `axis`.
      const double qd = dq[j];
      if (ddq != nullptr) {
        A[axis] += (*ddq)[j];
      }
      if (prismatic) {
        // V x e_z(linear) * qd = [w x e_z qd; 0]
        A[0] += V[4] * qd;
        A[1] -= V[3] * qd;
      } else {
        // V x e_z(angular) * qd = [v x e_z qd; w x e_z qd]
        A[0] += V[1] * qd;
        A[1] -= V[0] * qd;
        A[3] += V[4] * qd;
        A[4] -= V[3] * qd;
      }
      V[axis] += qd;
    } else {
      X = body.X_parent_joint;
      MotionToChildFast(X, data->V[p], V);
      MotionToChildFast(X, data->A[p], A);
    }
    Compose(data->X_base_body[p], X, data->X_base_body[b]);
    if constexpr (kWithInertia) {
      InertialWrench(body.inertia, V, A, data->f[b]);
    }
  }
  data->kinematics_valid = true;
  data->motion_valid = true;
}

Status CheckInputs(const Model& model, const Eigen::Ref<const VecX>& q) {
  if (q.size() != model.nq()) {
    return Status::kBadSize;
  }
  if (!q.allFinite()) {
    return Status::kNonFinite;
  }
  return Status::kOk;
}

Status CheckInputs(const Model& model, const Eigen::Ref<const VecX>& q,
                   const Eigen::Ref<const VecX>& dq, const Eigen::Ref<const VecX>& ddq,
                   const BaseMotion& base) {
  if (q.size() != model.nq() || dq.size() != model.nq() || ddq.size() != model.nq()) {
    return Status::kBadSize;
  }
  if (!q.allFinite() || !dq.allFinite() || !ddq.allFinite() ||
      !base.proper_acceleration.allFinite() || !base.angular_velocity.allFinite() ||
      !base.angular_acceleration.allFinite()) {
    return Status::kNonFinite;
  }
  return Status::kOk;
}

bool DataMatches(const Model& model, const Data& data) {
  return static_cast<int>(data.V.size()) == model.nbodies() && data.nq == model.nq();
}

}  // namespace

Status ForwardKinematics(const Model& model, Data* data, const Eigen::Ref<const VecX>& q) {
  if (data == nullptr || !DataMatches(model, *data)) {
    return Status::kBadSize;
  }
  data->kinematics_valid = data->motion_valid = data->rnea_valid = false;
  if (const Status s = CheckInputs(model, q); s != Status::kOk) {
    return s;
  }
  return PositionPass(model, data, q);
}

Status ForwardKinematics(const Model& model, Data* data, const Eigen::Ref<const VecX>& q,
                         const Eigen::Ref<const VecX>& dq, const Eigen::Ref<const VecX>& ddq,
                         const BaseMotion& base) {
  if (data == nullptr || !DataMatches(model, *data)) {
    return Status::kBadSize;
  }
  data->kinematics_valid = data->motion_valid = data->rnea_valid = false;
  if (const Status s = CheckInputs(model, q, dq, ddq, base); s != Status::kOk) {
    return s;
  }
  MotionPass<false>(model, data, q, dq, &ddq, base);
  return Status::kOk;
}

Transform FramePose(const Model& model, const Data& data, FrameIndex frame) {
  const Frame& f = model.frames()[frame];
  return data.X_base_body[f.body] * f.X_body_frame;
}

Vec6 FrameVelocity(const Model& model, const Data& data, FrameIndex frame) {
  const Frame& f = model.frames()[frame];
  return f.X_body_frame.MotionToChild(data.V[f.body]);
}

Vec6 FrameProperAcceleration(const Model& model, const Data& data, FrameIndex frame) {
  const Frame& f = model.frames()[frame];
  const Vec6 V = f.X_body_frame.MotionToChild(data.V[f.body]);
  Vec6 A = f.X_body_frame.MotionToChild(data.A[f.body]);
  // Spatial -> classical acceleration of the origin: a = a_spatial + w x v.
  A.head<3>() += V.tail<3>().cross(V.head<3>());
  return A;
}

Status FrameJacobian(const Model& model, const Data& data, FrameIndex frame, JacobianFrame ref,
                     Eigen::Ref<Mat6X> J) {
  if (frame < 0 || frame >= static_cast<FrameIndex>(model.frames().size())) {
    return Status::kBadIndex;
  }
  if (J.cols() != model.nq() || !DataMatches(model, data)) {
    return Status::kBadSize;
  }
  if (!data.kinematics_valid) {
    return Status::kNotComputed;
  }
  J.setZero();
  const Transform X_base_frame = FramePose(model, data, frame);
  const Vec3& p_f = X_base_frame.p;
  for (BodyIndex b = model.frames()[frame].body; b > 0; b = model.bodies()[b].parent) {
    const Body& body = model.bodies()[b];
    if (body.kind != BodyJointKind::kMoving) {
      continue;
    }
    const Transform& X = data.X_base_body[b];
    const Vec3 axis = X.R.col(2);
    auto col = J.col(body.joint);
    if (IsPrismatic(model, body)) {
      col.head<3>() = axis;
    } else {
      col.head<3>() = axis.cross(p_f - X.p);
      col.tail<3>() = axis;
    }
    if (ref == JacobianFrame::kLocal) {
      col.head<3>() = X_base_frame.R.transpose() * col.head<3>().eval();
      col.tail<3>() = X_base_frame.R.transpose() * col.tail<3>().eval();
    }
  }
  return Status::kOk;
}

namespace {

void BackwardPass(const Model& model, Data* data, std::span<const ExternalWrench> external,
                  Eigen::Ref<VecX> tau) {
  for (const ExternalWrench& e : external) {
    const Frame& f = model.frames()[e.frame];
    data->f[f.body] -= f.X_body_frame.ForceToParent(e.F_frame);
  }
  const auto& bodies = model.bodies();
  for (BodyIndex b = model.nbodies() - 1; b > 0; --b) {
    const Body& body = bodies[b];
    const Vec6& fb = data->f[b];
    if (body.kind == BodyJointKind::kMoving) {
      tau[body.joint] = fb[IsPrismatic(model, body) ? 2 : 5];
    }
    AddForceToParent(data->X_parent_body[b], fb, data->f[body.parent]);
  }
  data->base_wrench = data->f[0];
  data->rnea_valid = true;
}

}  // namespace

Status Rnea(const Model& model, Data* data, const Eigen::Ref<const VecX>& q,
            const Eigen::Ref<const VecX>& dq, const Eigen::Ref<const VecX>& ddq,
            const BaseMotion& base, std::span<const ExternalWrench> external,
            Eigen::Ref<VecX> tau) {
  if (data == nullptr || !DataMatches(model, *data) || tau.size() != model.nq()) {
    return Status::kBadSize;
  }
  data->kinematics_valid = data->motion_valid = data->rnea_valid = false;
  if (const Status s = CheckInputs(model, q, dq, ddq, base); s != Status::kOk) {
    return s;
  }
  const auto nframes = static_cast<FrameIndex>(model.frames().size());
  for (const ExternalWrench& e : external) {
    if (e.frame < 0 || e.frame >= nframes) {
      return Status::kBadIndex;
    }
    if (!e.F_frame.allFinite()) {
      return Status::kNonFinite;
    }
  }
  MotionPass<true>(model, data, q, dq, &ddq, base);
  BackwardPass(model, data, external, tau);
  return Status::kOk;
}

Status SensorWrench(const Model& model, const Data& data, SensorIndex sensor, Vec6* reading) {
  if (sensor < 0 || sensor >= static_cast<SensorIndex>(model.sensors().size()) ||
      reading == nullptr) {
    return Status::kBadIndex;
  }
  if (!DataMatches(model, data)) {
    return Status::kBadSize;
  }
  if (!data.rnea_valid) {
    return Status::kNotComputed;
  }
  const FtSensor& s = model.sensors()[sensor];
  // f[body]: tree parent on the tree-child subtree. Child-to-parent in the URDF's sense:
  const bool negate = s.child_is_tree_child == (s.direction == FtDirection::kChildToParent);
  const Vec6 F_body = negate ? Vec6(-data.f[s.body]) : data.f[s.body];
  const Vec6 F_base = data.X_base_body[s.body].ForceToParent(F_body);
  *reading = FramePose(model, data, s.frame).ForceToChild(F_base);
  return Status::kOk;
}

Status Crba(const Model& model, Data* data, const Eigen::Ref<const VecX>& q, Eigen::Ref<MatX> M) {
  const int n = 6 + model.nq();
  if (data == nullptr || !DataMatches(model, *data) || M.rows() != n || M.cols() != n) {
    return Status::kBadSize;
  }
  if (const Status s = ForwardKinematics(model, data, q); s != Status::kOk) {
    return s;
  }
  const auto& bodies = model.bodies();
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    data->Ic[b] = bodies[b].inertia;
  }
  for (BodyIndex b = model.nbodies() - 1; b > 0; --b) {
    data->Ic[bodies[b].parent] += data->Ic[b].ToParent(data->X_parent_body[b]);
  }
  M.setZero();
  M.topLeftCorner<6, 6>() = data->Ic[0].Matrix();
  for (BodyIndex i = 1; i < model.nbodies(); ++i) {
    if (bodies[i].kind != BodyJointKind::kMoving) {
      continue;
    }
    const int ci = 6 + bodies[i].joint;
    Vec6 F = data->Ic[i] * data->S[i];
    M(ci, ci) = data->S[i].dot(F);
    BodyIndex j = i;
    while (j > 0) {
      F = data->X_parent_body[j].ForceToParent(F);
      j = bodies[j].parent;
      if (j == 0) {
        M.block<6, 1>(0, ci) = F;
        M.block<1, 6>(ci, 0) = F.transpose();
      } else if (bodies[j].kind == BodyJointKind::kMoving) {
        const int cj = 6 + bodies[j].joint;
        M(cj, ci) = M(ci, cj) = data->S[j].dot(F);
      }
    }
  }
  return Status::kOk;
}

Status Bias(const Model& model, Data* data, const Eigen::Ref<const VecX>& q,
            const Eigen::Ref<const VecX>& dq, const Vec3& base_angular_velocity,
            Eigen::Ref<VecX> h) {
  const int n = model.nq();
  if (data == nullptr || !DataMatches(model, *data) || h.size() != 6 + n || q.size() != n ||
      dq.size() != n) {
    return Status::kBadSize;
  }
  if (!q.allFinite() || !dq.allFinite() || !base_angular_velocity.allFinite()) {
    return Status::kNonFinite;
  }
  const BaseMotion base{Vec3::Zero(), base_angular_velocity, Vec3::Zero()};
  data->kinematics_valid = data->motion_valid = data->rnea_valid = false;
  MotionPass<true>(model, data, q, dq, nullptr, base);
  BackwardPass(model, data, {}, h.tail(n));
  h.head<6>() = data->base_wrench;
  return Status::kOk;
}

}  // namespace wbe::core
