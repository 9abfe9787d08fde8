#pragma once
/// Kinematics and dynamics on a Model. Every function here is *cycle*: it never allocates and
/// never throws, and reports bad arguments through Status. Buffers live in Data, sized once by
/// its constructor (setup).
///
/// Base convention: the base body's motion is given in base-link coordinates as
///   proper_acceleration  a - g of the base origin (what an ideal accelerometer there reads:
///                        [0, 0, 9.81] for an upright resting base whose z points up) [m/s^2]
///   angular_velocity     w [rad/s]
///   angular_acceleration dw/dt [rad/s^2]
/// The base linear velocity never changes forces (Galilean invariance) and is taken as zero, so
/// body twists carry the base's angular velocity only. A fixed base with gravity is
/// BaseMotion::Fixed(g_base).
///
/// Floating-base generalised coordinates: nu = [base twist (6: linear; angular); dq (nq)], and
/// with a = [proper_acceleration; angular_acceleration; ddq]:
///   Rnea(q, dq, ddq, base) = [base wrench; tau] = M(q) a + Bias(q, dq, w)
/// Gravity enters only through proper_acceleration.

#include <span>

#include "wbe/core/model.hpp"

namespace wbe::core {

enum class Status {
  kOk = 0,
  kBadSize,      ///< a vector or matrix has the wrong size
  kNonFinite,    ///< an input holds NaN or infinity
  kBadIndex,     ///< a frame, joint or sensor index out of range
  kNotComputed,  ///< a function needs a prior call (e.g. SensorWrench before Rnea)
  kIllPosed,     ///< a linear system is rank-deficient
};
std::string_view ToString(Status status);

struct BaseMotion {
  Vec3 proper_acceleration = Vec3(0.0, 0.0, 9.81);
  Vec3 angular_velocity = Vec3::Zero();
  Vec3 angular_acceleration = Vec3::Zero();
  /// A base that does not move, with gravity g (base coordinates, e.g. [0, 0, -9.81]).
  static BaseMotion Fixed(const Vec3& gravity_base) {
    return {-gravity_base, Vec3::Zero(), Vec3::Zero()};
  }
};

/// A wrench the environment exerts on the robot, applied at a frame's origin, in that frame's
/// coordinates ([f; n], N and N m).
struct ExternalWrench {
  FrameIndex frame = kNone;
  Vec6 F_frame = Vec6::Zero();
};

enum class JacobianFrame {
  kLocal,         ///< twist of the frame, in the frame's own coordinates
  kBaseAligned,   ///< twist of the frame's origin, in base-link axes
};

/// Per-model scratch and results. Setup: the constructor allocates everything.
class Data {
 public:
  explicit Data(const Model& model);

  // --- ForwardKinematics results, per body ---
  std::vector<Transform> X_parent_body;  ///< body pose in its parent body
  std::vector<Transform> X_base_body;    ///< body pose in the base link frame
  std::vector<Vec6> V;  ///< twist, body coordinates
  std::vector<Vec6> A;  ///< proper spatial acceleration (gravity folded in), body coordinates
  // --- Rnea results ---
  /// Wrench that body b's parent exerts on the subtree rooted at b, across b's inbound joint,
  /// about b's origin, in b's coordinates. f[0] is the wrench the world must exert on the base.
  std::vector<Vec6> f;
  Vec6 base_wrench = Vec6::Zero();  ///< = f[0]: the base residual, base-link coordinates
  // --- bookkeeping ---
  bool kinematics_valid = false;  ///< positions valid
  bool motion_valid = false;      ///< velocities and accelerations valid
  bool rnea_valid = false;
  int nq = 0;

  // scratch (internal)
  std::vector<SpatialInertia> Ic;  ///< composite inertias (Crba)
  std::vector<Vec6> S;             ///< motion subspace per body, body coordinates (0 for cuts)
};

/// Positions only: X_parent_body, X_base_body. q has nq entries.
Status ForwardKinematics(const Model& model, Data* data, const Eigen::Ref<const VecX>& q);

/// Positions, twists and proper accelerations of every body.
Status ForwardKinematics(const Model& model, Data* data, const Eigen::Ref<const VecX>& q,
                         const Eigen::Ref<const VecX>& dq, const Eigen::Ref<const VecX>& ddq,
                         const BaseMotion& base);

/// Pose of a frame in the base link frame (after ForwardKinematics). X_base_frame.
Transform FramePose(const Model& model, const Data& data, FrameIndex frame);
/// Twist of a frame (its origin's velocity; angular), in the frame's coordinates.
Vec6 FrameVelocity(const Model& model, const Data& data, FrameIndex frame);
/// Proper acceleration of a frame: [a_origin - g; dw/dt], frame coordinates (classical
/// acceleration of the origin, as an accelerometer there would read it).
Vec6 FrameProperAcceleration(const Model& model, const Data& data, FrameIndex frame);

/// Geometric Jacobian (6 x nq) of a frame with respect to the joints on the path from the base
/// to the frame (other columns zero): twist = J dq, [linear; angular]. After ForwardKinematics.
Status FrameJacobian(const Model& model, const Data& data, FrameIndex frame, JacobianFrame ref,
                     Eigen::Ref<Mat6X> J);

/// Inverse dynamics. Runs the full ForwardKinematics, then the backward pass with the given
/// external wrenches. tau (nq) receives the joint torques [N m] / forces [N];
/// data->base_wrench the wrench the world must exert on the base; data->f every joint's
/// transmitted wrench (see Data::f).
Status Rnea(const Model& model, Data* data, const Eigen::Ref<const VecX>& q,
            const Eigen::Ref<const VecX>& dq, const Eigen::Ref<const VecX>& ddq,
            const BaseMotion& base, std::span<const ExternalWrench> external,
            Eigen::Ref<VecX> tau);

/// Predicted reading of a selected F/T sensor after Rnea, in the URDF's declared frame and
/// direction ([f; n], N and N m): with frame "child" and direction "child_to_parent", the wrench
/// that the child link exerts on the parent link, about the child frame's origin, in child axes.
Status SensorWrench(const Model& model, const Data& data, SensorIndex sensor, Vec6* reading);

/// Floating-base mass matrix, (6 + nq) square, for nu = [base twist; dq] (see top).
Status Crba(const Model& model, Data* data, const Eigen::Ref<const VecX>& q, Eigen::Ref<MatX> M);

/// Velocity-product terms h(q, dq, w_base), size 6 + nq (see top). Gravity is not in h: it
/// enters through the base proper acceleration.
Status Bias(const Model& model, Data* data, const Eigen::Ref<const VecX>& q,
            const Eigen::Ref<const VecX>& dq, const Vec3& base_angular_velocity,
            Eigen::Ref<VecX> h);

}  // namespace wbe::core
