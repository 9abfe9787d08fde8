#pragma once
/// The simulated iCub: a Bullet btMultiBody built from a wbe::core::Model (see docs/sim.md).
///
/// One Bullet link per core *body* (composite rigid body). A Bullet link frame sits at its
/// body's centre of mass with the principal axes of its inertia (Bullet needs a diagonal
/// inertia); the constant pose X_body_link of that frame in the core body frame is kept, so
/// every frame of the core model can be located on the Bullet links. F/T sensor cuts are fixed
/// Bullet links, so the wrench across them is a per-link quantity.
///
/// Ground truth ("truth") is computed from Bullet's own quantities only, never from wbe's RNEA:
/// the state at the start of a step, the exact per-step generalised accelerations
/// (v_{n+1} - v_n) / dt of Bullet's semi-implicit Euler step (which include every constraint
/// impulse), the contact impulses Bullet's solver applied, the wrenches this class applied, and
/// a Newton-Euler pass over the Bullet links. So truth at t_n is (q_n, dq_n, ddq_n) with the
/// wrenches that produced ddq_n: exactly consistent, to rounding, with Bullet's motion.
///
/// Regimes: the constructor and SetState are *setup* (allocate, may throw std::runtime_error
/// naming the model/frame). SetJointTorques, AddExternalWrench, Step and the accessors are
/// *cycle*: they never throw, and allocate nothing after the first steps (Bullet's own contact
/// caches may grow when new contacts appear).

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"
#include "wbe/sim/meshes.hpp"

class btCompoundShape;

namespace wbe::sim {

using core::BodyIndex;
using core::FrameIndex;
using core::JointIndex;
using core::Mat3;
using core::Transform;
using core::Vec3;
using core::Vec6;
using core::VecX;

/// A box collision shape attached to a frame of the model.
struct BoxCollider {
  std::string frame;                 ///< any frame (URDF link) of the model
  Vec3 size = Vec3::Constant(0.01);  ///< full edge lengths [m]
  Transform X_frame_box;             ///< pose of the box centre in the frame
};

/// A compliant wall: a static box whose contact with the robot is a spring-damper of the given
/// stiffness and damping *as a whole* (divided over the contact points, see docs/sim.md), for
/// stiffness experiments: pressed with a force F it deflects F / stiffness.
struct CompliantWall {
  Transform X_world_wall;            ///< pose of the box centre in the world
  Vec3 size = Vec3(0.05, 1.0, 1.0);  ///< full edge lengths [m]
  double stiffness = 2000.0;         ///< [N/m]
  double damping = 20.0;             ///< [N s/m]
  double friction = 0.5;
};

struct PlantOptions {
  double time_step = 0.001;  ///< [s]
  bool fixed_base = true;
  /// Pose of the base link (the model's body 0 frame) in the world at the start.
  Transform X_world_base = Transform::Identity();
  Vec3 gravity_world = Vec3(0.0, 0.0, -9.81);  ///< [m/s^2]
  bool ground = false;                         ///< a plane z = ground_height
  double ground_height = 0.0;                  ///< [m]
  double ground_friction = 1.0;
  /// Ground compliance, of the robot's whole contact with the ground [N/m], [N s/m]; a
  /// stiffness of 0 is a rigid ground (Bullet's default contact).
  double ground_stiffness = 0.0;
  double ground_damping = 0.0;
  /// Colliders from the URDF's <collision> elements: convex hulls of the STL meshes (reduced
  /// to the support points of `hull_directions` directions), URDF boxes, spheres, cylinders;
  /// a box with the link's inertia when a mesh is missing or unreadable (with a warning).
  bool urdf_colliders = true;
  int hull_directions = 128;
  /// Where `package://PKG/...` mesh URIs are looked for after the URDF's ancestors: directories
  /// holding packages (ResolveMeshUri).
  std::vector<std::filesystem::path> package_roots;
  std::vector<BoxCollider> boxes;
  std::optional<CompliantWall> wall;
  bool joint_limits = true;  ///< Bullet joint-limit constraints at the URDF limits
  int solver_iterations = 30;
};

/// A wrench the environment exerts on a body: a force at a point fixed in `frame` plus a
/// moment, in the frame's axes or in world axes.
struct FrameWrench {
  FrameIndex frame = core::kNone;
  Vec3 point = Vec3::Zero();   ///< application point, frame coordinates [m]
  Vec3 force = Vec3::Zero();   ///< [N]
  Vec3 moment = Vec3::Zero();  ///< pure moment [N m]
  bool world_axes = false;     ///< force and moment in world axes (else the frame's)
};

/// Truth at the start t_n of the last step (see the file comment).
struct PlantTruth {
  double t = 0.0;  ///< [s]
  VecX q, dq, ddq;
  Transform X_world_base;  ///< pose of the base link frame (body 0)
  /// Base link frame motion, base coordinates: origin velocity and angular velocity.
  Vec3 base_linear_velocity = Vec3::Zero();
  Vec3 base_angular_velocity = Vec3::Zero();
  Vec3 base_angular_acceleration = Vec3::Zero();
  Vec3 base_proper_acceleration = Vec3::Zero();  ///< a - g of the base link origin [m/s^2]
  /// Generalised force across each moving joint [N m] or [N] (actuator plus any joint-limit
  /// constraint), from the Newton-Euler pass.
  VecX tau;
  /// tau_e: the joint-space projection of every external wrench except gravity (contacts,
  /// pushes), sum_c J_c^T F_c with Jacobians rooted at the base.
  VecX tau_external;
  /// Per model sensor (model.sensors() order): the reading in the URDF's declared frame and
  /// direction, as core::SensorWrench defines it.
  std::vector<Vec6> ft;
  /// Per body: the total contact wrench (ground, wall) on it, about the frame of the body's
  /// root link, in that frame's coordinates. Zero when not in contact.
  std::vector<Vec6> contact_wrench;
  std::vector<bool> in_contact;
  /// What the world exerts on the base besides contacts and pushes, about the base link frame's
  /// origin, in its axes: the mount's reaction for a fixed base; zero (to rounding) for a
  /// floating base, which checks the truth's consistency.
  Vec6 base_wrench = Vec6::Zero();
  /// Per body: the total wrench applied by AddExternalWrench, about the body's root link frame.
  std::vector<Vec6> applied_wrench;
  int contact_points = 0;
  /// Bullet's penetration depth of the penetrating contact points (distance <= 0) at the step's
  /// start: their mean and maximum [m] (0 without contact). On a compliant object at rest the
  /// contact force is its stiffness times the mean (docs/sim.md).
  double penetration_mean = 0.0;
  double penetration_max = 0.0;
};

class Plant {
 public:
  /// Setup: builds the Bullet world and multibody. Throws std::runtime_error naming the body
  /// or frame on a defect (a massless body, an unknown collider frame).
  Plant(const core::Model& model, const PlantOptions& options);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// Setup: joint positions/velocities (model joint order), base pose and base link origin
  /// twist (world coordinates). Throws std::invalid_argument on wrong sizes.
  void SetState(const VecX& q, const VecX& dq, const Transform& X_world_base,
                const Vec3& v_base_world = Vec3::Zero(), const Vec3& w_base_world = Vec3::Zero());

  /// Cycle: joint torques (model joint order) held for the next Step, applied as equal and
  /// opposite link torques on the joint's child and parent. Returns kBadSize on wrong size.
  core::Status SetJointTorques(const Eigen::Ref<const VecX>& tau);
  /// Cycle: adds an external wrench for the next Step only (capacity: 32 per step).
  core::Status AddExternalWrench(const FrameWrench& wrench);

  /// Cycle: advances one time step; afterwards truth() describes the step's start.
  core::Status Step();

  [[nodiscard]] const PlantTruth& truth() const { return truth_; }
  [[nodiscard]] const core::Model& model() const { return model_; }
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] double time_step() const { return options_.time_step; }
  [[nodiscard]] const PlantOptions& options() const { return options_; }
  /// The collision shapes made at setup (URDF colliders, fallbacks, scenario boxes).
  [[nodiscard]] const std::vector<LinkCollider>& colliders() const { return colliders_; }
  /// Setup: the lowest world height [m] of any collider at the current state (+inf without
  /// colliders); standing uses it to put the robot on the ground.
  [[nodiscard]] double LowestColliderHeight() const;
  /// Setup defects that did not stop the plant (a missing mesh and its fallback, ...), each
  /// naming the link and the file.
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }

  /// Cycle: current (end of last step) joint positions and velocities, model order.
  void JointState(Eigen::Ref<VecX> q, Eigen::Ref<VecX> dq) const;

  /// Kinematics at truth().t (start of the last step; before the first Step, the set state).
  [[nodiscard]] Transform FramePoseWorld(FrameIndex frame) const;
  /// Proper acceleration [a - g; dw/dt] and twist [v; w] of a frame's origin, frame coordinates.
  [[nodiscard]] Vec6 FrameProperAcceleration(FrameIndex frame) const;
  [[nodiscard]] Vec6 FrameVelocity(FrameIndex frame) const;

  // --- Bullet's own state, for validation (current state, after the last step) ---
  /// Spatial momentum of one body from Bullet's link velocities: [linear; angular about the
  /// world origin], world coordinates.
  [[nodiscard]] Vec6 BodyMomentumWorld(BodyIndex body) const;
  /// World COM position of a body (Bullet link origin).
  [[nodiscard]] Vec3 BodyComWorld(BodyIndex body) const;
  /// Kinetic energy from Bullet's link velocities, gravitational potential energy, their sum [J].
  [[nodiscard]] double KineticEnergy() const;
  [[nodiscard]] double PotentialEnergy() const;
  [[nodiscard]] double MechanicalEnergy() const;
  /// The pose of each Bullet link frame in its core body frame (COM, principal axes).
  [[nodiscard]] const Transform& X_body_link(BodyIndex body) const { return X_body_link_[body]; }

 private:
  struct Bullet;
  void BuildUrdfColliders(const std::vector<btCompoundShape*>& compounds);
  void CaptureStartKinematics();
  void ForwardAccelerations();
  void NewtonEuler();
  void GatherContacts();

  const core::Model& model_;
  PlantOptions options_;
  std::unique_ptr<Bullet> bt_;
  double time_ = 0.0;
  int nb_ = 0;
  int nq_ = 0;

  // constant per body
  std::vector<Transform> X_body_link_;
  std::vector<double> mass_;
  std::vector<Vec3> inertia_diag_;
  std::vector<int> dof_of_joint_;       ///< Bullet dof index of each model joint
  std::vector<Vec3> axis_link_;         ///< joint axis in the Bullet link frame (moving bodies)
  std::vector<FrameIndex> body_frame_;  ///< the frame of each body's root link

  // per step, per body, world coordinates, at t_n
  std::vector<Mat3> R_;                      ///< R_world_link
  std::vector<Vec3> c_;                      ///< COM
  std::vector<Vec3> w_, v_, alpha_, a_;      ///< angular velocity, COM velocity, their derivatives
  std::vector<Vec3> f_ext_, n_ext_;          ///< external force, moment about the COM (no gravity)
  std::vector<Vec3> f_contact_, n_contact_;  ///< the contact part of f_ext_, n_ext_
  std::vector<Vec3> f_applied_, n_applied_;  ///< the AddExternalWrench part
  std::vector<Vec3> F_sub_, N_sub_;          ///< subtree wrench from parent, about world origin
  std::vector<Vec3> Fe_sub_, Ne_sub_;        ///< subtree external wrench, about world origin
  VecX u_start_, u_end_, tau_cmd_, q_start_;
  std::vector<FrameWrench> pending_;
  std::vector<LinkCollider> colliders_;
  std::vector<std::string> warnings_;
  PlantTruth truth_;
};

}  // namespace wbe::sim
