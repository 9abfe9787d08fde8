#pragma once
// Internal (never installed): Estimator::Impl, the workspace and state behind the public
// Estimator, shared by estimator.cpp (setup and the cycle, one function per equation of the
// paper) and offset_calibration.cpp.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "contact_planning.hpp"
#include "ft_preprocessing.hpp"
#include "wbe/core/estimator.hpp"

namespace wbe::core {

struct Estimator::Impl {
  /// Static description of a sub-model.
  struct SubModelPlan {
    BodyIndex root = 0;
    SensorIndex above = kNone;  ///< the sensor whose cut enters the root (kNone: base piece)
    std::vector<SensorIndex> below;  ///< sensors whose cut body's parent lies in this piece
    struct Bound {
      SensorIndex sensor = kNone;
      double sign = 1.0;  ///< wrench the other side exerts on this sub-model = sign * reading
    };
    std::vector<Bound> sensors;
  };
  /// Per sensor, compact: its measurement frame's body and pose there, and its cut body.
  struct SensorPlan {
    BodyIndex meas_body = 0;
    Transform X_body_meas;
    BodyIndex cut_body = 0;
  };

  explicit Impl(const Model& robot)
      : model(&robot),
        data(robot),
        ref_data(robot),
        nq(robot.nq()),
        nbodies(robot.nbodies()),
        nsub(static_cast<int>(robot.submodels().size())),
        nsensors(static_cast<int>(robot.sensors().size())) {}
  /// Capacities for the cycle path. std::vector copies keep sizes, not capacities: every copy
  /// of an Impl must call this again.
  void ReserveAll();

  const Model* model;
  Data data;      ///< the per-sample workspace
  Data ref_data;  ///< kinematics at the reference configuration (setup-time rank checks)
  int nq;
  int nbodies;
  int nsub;
  int nsensors;
  std::vector<SubModelPlan> plans;
  std::vector<SensorPlan> sensor_plans;
  detail::ContactSet active;
  detail::ContactSet scratch;     ///< SetContacts validates into this, then swaps
  detail::ContactSet sample_set;  ///< a sample's contacts_override
  detail::ContactSolver solver;

  // IMU.
  FrameIndex imu_frame = 0;
  bool imu_at_base = true;
  bool imu_moves = false;           ///< moving joints between the base and the IMU
  Transform X_base_imu;             ///< constant when !imu_moves
  std::vector<BodyIndex> imu_path;  ///< bodies from the base (excluded) to the IMU's, ascending

  // Per sample.
  VecX tau_id;  ///< RNEA with no external wrench [N m]
  std::vector<SensorHealth> health;
  std::vector<Vec6> W_base;  ///< per sensor: the reading at the base origin, base coordinates
  std::vector<Vec6> G_base;  ///< per sensor: f[cut body] (the subtree's need), base coordinates
  /// Per body: the contact wrenches on its subtree, at the base origin, base coordinates.
  std::vector<Vec6> E;
  std::vector<char> bad;          ///< per body: an invalid contact in its subtree
  std::vector<char> submodel_ok;  ///< per sub-model: its contact wrenches are valid
  std::vector<Vec6> wrench;       ///< per active contact, contact frame
  std::vector<Vec6> wrench_base;  ///< the same at the base origin, base coordinates

  /// Per EstimatorOptions::limbs: the joints' model indices.
  std::vector<std::vector<JointIndex>> limb_joints;

  // Filters.
  detail::FtLowpass ft_lowpass;
  detail::DerivativeFilter derivatives;

  // Contact localisation (locator.hpp): per sub-model, the located body (kNone: use the
  // configured contacts) and the located pure force at the base origin, base coordinates.
  std::optional<ContactLocator> locator;
  std::vector<BodyIndex> located_body;
  std::vector<Vec6> located_wrench_base;
  /// Cycle: runs the locator on sub-model s's residual when it is localised and its contacts
  /// were solved (`solved`); sets located_body/located_wrench_base when a point is found and
  /// the sub-model has a single configured contact.
  void LocateContact(const detail::ContactSet& set, SubModelIndex s, const Vec6& residual,
                     double t, bool solved, EstimatorOutput* out);
  /// Cycle: tau_e of the located forces, walking each located body's path to the base.
  void ProjectLocated(EstimatorOutput* out) const;

  // Offset calibration.
  bool calibrating = false;
  std::vector<Contact> calib_condition;
  std::vector<Vec6> calib_sum;
  std::vector<int> calib_count;
  std::vector<SensorHealth> calib_last_health;

  /// Cycle: plans `contacts` into `scratch` and, when valid, makes them the active set (the old
  /// set stays otherwise; the reason goes to `diag` when given).
  Status ReplaceContacts(std::span<const Contact> contacts, detail::PlanDiagnosis* diag);

  // --- cycle: the steps of Estimate, in order -------------------------------------------------
  /// True when `out` is shaped as MakeOutput makes it (else Estimate writes nothing).
  [[nodiscard]] bool OutputShaped(const EstimatorOutput* out) const;
  /// Sizes, finiteness and the sample's contact override (planned into sample_set); the
  /// contact set to use goes to *set. Not kOk: the sample is rejected (Reject has run).
  Status CheckSample(const EstimatorOptions& options, const EstimatorInput& in,
                     EstimatorOutput* out, const detail::ContactSet** set);
  /// EstimatorInput::imu -> base motion, base coordinates. May run one kinematics pass (data).
  BaseMotion BaseFromImu(const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& dq_in,
                         const Eigen::Ref<const VecX>& ddq_in, const BaseMotion& imu);
  /// Per sensor: health, the preprocessed and low-passed reading moved to the base origin
  /// (W_base, base coordinates) and the need of the subtree beyond its cut (G_base). After the
  /// no-contact RNEA (data).
  void PreprocessSensors(const EstimatorOptions& options, const EstimatorInput& in,
                         EstimatorOutput* out);
  /// True when every sensor bounding the sub-model is healthy in this sample.
  [[nodiscard]] bool SensorsOk(const SubModelPlan& plan) const;
  /// Eq. 5-6 for one sub-model: the wrench its contacts must exert on it, at the base origin
  /// in base coordinates [N; N m]: H_s - sum over its bounding sensors of sign * X_0m^* y.
  /// H_s is eq. 5's internal wrench F_i (what the motion and gravity of its bodies need,
  /// X_0r^* G_r - sum_k X_0k^* G_k, from the contact-free RNEA); the sensor sum is eq. 4's
  /// measurement F_s (what the neighbours exert through the sensors). This is eq. 6's
  /// F_e = F_s - F_i with the sign of a balance: the environment's wrench on the robot.
  [[nodiscard]] Vec6 SubModelResidual(const SubModelPlan& plan) const;
  /// Eq. 7-8 for sub-model s: its contacts' wrenches from the residual (base origin, base
  /// coordinates): F_c = (X_0c^*)^-1 F_e for one full wrench, else the rank-checked least
  /// squares over the contact columns. Writes wrench (contact frame) and wrench_base (base
  /// origin, base coordinates) for the sub-model's contacts; kSingular (wrenches left as they
  /// were) when the columns are rank-deficient at this q.
  SubModelHealth SolveContacts(const detail::ContactSet& set, SubModelIndex s,
                               const Vec6& residual);
  /// Eq. 9: tau_e = sum_c J_c^T F_c into out->external_joint_torques [N m] and joint_valid
  /// (false beyond a withheld contact), by summing wrench_base towards the base along the
  /// contacts' paths. Leaves E and bad all zero.
  void ProjectOnJoints(const detail::ContactSet& set, EstimatorOutput* out);
  /// Joint torques with the estimated contacts applied: tau_id - tau_e (= RNEA with the contact
  /// wrenches as external wrenches), 0 where !joint_valid [N m].
  void JointTorques(EstimatorOutput* out) const;
  /// Copies the whole-body torques, tau_e and validity into out->limbs.
  void FillLimbs(EstimatorOutput* out) const;
  /// A rejected sample: every output zero, every flag false, sensor health where computable.
  void Reject(const EstimatorInput& in, EstimatorOutput* out, bool ft_sizes_ok,
              const EstimatorOptions& options) const;
};

}  // namespace wbe::core
