// The whole-body estimator (see docs/estimator.md for the method and every convention).
//
// Per sample (cycle, no allocation):
//   1. inputs checked; the contact set (or the sample's override) validated;
//   2. dq, ddq from the input or the derivative filter;
//   3. the IMU reading moved to the base (one extra kinematics pass only when joints lie
//      between the base and the IMU);
//   4. one RNEA with no external wrench: every body's inertial wrench h_b = I A + V x* I V,
//      accumulated into subtree sums G_b (Data::f), and the no-contact torques tau_id;
//   5. per sub-model s with root body r, everything at the base origin in base coordinates:
//      H_s = sum_{b in s} X_0b^* h_b, obtained as X_0r^* G_r - sum_k X_0k^* G_k over the cut
//      bodies k just below s (the parts beyond s removed);
//      balance  H_s = sum_{bounding sensors} (wrench the other side exerts on s)
//                   + sum_{contacts c of s} X_0c^* F_c,   solved for the F_c;
//   6. tau_e = sum_c J_c^T F_c by summing the contact wrenches (base frame) towards the base
//      along their paths, tau_e[j] = axis_j . (wrench at joint j's origin); joint torques =
//      tau_id - tau_e (= RNEA with the contacts applied).

#include "wbe/core/estimator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include <Eigen/Dense>

namespace wbe::core {

// ToString of ContactKind, SensorHealth and SubModelHealth: core/src/wire_names.cpp.

namespace {

constexpr int kMaxUnknowns = 6;
/// A pivot of the contact matrix's QR below this fraction of the largest counts as zero.
constexpr double kRankTolerance = 1e-7;
constexpr double kTwoPi = 6.283185307179586;

using Mat6K = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxUnknowns>;
using VecK = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;
using ContactQr = Eigen::ColPivHouseholderQR<Mat6K>;

int Unknowns(ContactKind kind) {
  switch (kind) {
    case ContactKind::kWrench:
      return 6;
    case ContactKind::kForce:
      return 3;
    case ContactKind::kForceDirection:
      return 1;
  }
  return 0;
}

/// Transform::ForceToParent / ForceToChild, inlined here for the per-sample loops.
[[gnu::always_inline]] inline Vec6 ForceUp(const Transform& X, const Vec6& F) {
  Vec6 out;
  out.head<3>().noalias() = X.R * F.head<3>();
  out.tail<3>().noalias() = X.R * F.tail<3>();
  out.tail<3>() += X.p.cross(out.head<3>());
  return out;
}
[[gnu::always_inline]] inline Vec6 ForceDown(const Transform& X, const Vec6& F) {
  Vec6 out;
  const Vec3 n = F.tail<3>() - X.p.cross(F.head<3>());
  out.head<3>().noalias() = X.R.transpose() * F.head<3>();
  out.tail<3>().noalias() = X.R.transpose() * n;
  return out;
}

/// True when every coefficient is finite (a plain loop: cheaper than Eigen's allFinite()).
template <typename Derived>
bool Finite(const Eigen::DenseBase<Derived>& v) {
  bool ok = true;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    ok = ok && std::isfinite(v.derived().coeff(i));
  }
  return ok;
}

/// Discrete first-order low-pass gain for cutoff fc at period T (0: pass-through).
double LowpassGain(double cutoff_hz, double period) {
  if (cutoff_hz <= 0.0) {
    return 1.0;
  }
  return 1.0 - std::exp(-kTwoPi * cutoff_hz * period);
}

/// Setup: the whole-body balance of a calibration condition, decomposed: the matrix maps the
/// contacts' unknowns (`unknowns` in all) to a wrench at the base origin, base coordinates,
/// at the kinematics held by `data`.
Eigen::CompleteOrthogonalDecomposition<MatX> WholeBodyBalance(const Model& model,
                                                              const Data& data,
                                                              std::span<const Contact> condition,
                                                              int unknowns) {
  MatX A = MatX::Zero(6, unknowns);
  int col = 0;
  for (const Contact& c : condition) {
    const Mat6 X = FramePose(model, data, c.frame).ForceMatrix();
    const int u = Unknowns(c.kind);
    if (c.kind == ContactKind::kForceDirection) {
      A.col(col) = X.leftCols<3>() * c.direction;
    } else {
      A.middleCols(col, u) = X.leftCols(u);
    }
    col += u;
  }
  Eigen::CompleteOrthogonalDecomposition<MatX> cod;
  cod.setThreshold(kRankTolerance);
  cod.compute(A);
  return cod;
}

/// Why a contact set is refused, for messages.
enum class PlanProblem {
  kNone,
  kCapacity,
  kBadFrame,
  kBadKind,
  kBadDirection,
  kTooManyUnknowns,
  kNoContact,
  kRankDeficient,
};

/// Setup: throws one EstimatorError listing every problem, one a line; nothing when empty.
void ThrowIfAny(const std::vector<std::string>& problems) {
  if (problems.empty()) {
    return;
  }
  std::string all;
  for (const std::string& p : problems) {
    all += (all.empty() ? "" : "\n") + p;
  }
  throw EstimatorError(all);
}

/// Setup: the joints of each limb as model indices; every unknown joint, a joint in two
/// limbs (or twice in one) and an empty or repeated limb name go to `problems`.
std::vector<std::vector<JointIndex>> ResolveLimbs(const Model& model,
                                                  const std::vector<LimbSpec>& limbs,
                                                  const std::string& where,
                                                  std::vector<std::string>* problems) {
  std::vector<std::vector<JointIndex>> out(limbs.size());
  std::vector<int> limb_of_joint(static_cast<std::size_t>(model.nq()), -1);
  for (std::size_t l = 0; l < limbs.size(); ++l) {
    const LimbSpec& limb = limbs[l];
    const std::string label = "limb '" + limb.name + "'";
    if (limb.name.empty()) {
      problems->push_back(where + "limb #" + std::to_string(l) + " has an empty name");
    }
    for (std::size_t k = 0; k < l; ++k) {
      if (!limb.name.empty() && limbs[k].name == limb.name) {
        problems->push_back(where + label + " is given twice (limbs #" + std::to_string(k) +
                            " and #" + std::to_string(l) + ")");
      }
    }
    for (const std::string& name : limb.joints) {
      const std::optional<JointIndex> j = model.FindJoint(name);
      if (!j) {
        problems->push_back(where + label + ": unknown joint '" + name +
                            "': not a moving joint of " + model.source());
        continue;
      }
      int& owner = limb_of_joint[static_cast<std::size_t>(*j)];
      if (owner >= 0) {
        problems->push_back(where + label + ": joint '" + name + "' is already in limb '" +
                            limbs[static_cast<std::size_t>(owner)].name + "'");
        continue;
      }
      owner = static_cast<int>(l);
      out[l].push_back(*j);
    }
  }
  return out;
}

struct PlanDiagnosis {
  PlanProblem problem = PlanProblem::kNone;
  SubModelIndex submodel = kNone;
  int contact = kNone;  ///< offending contact index (frame, kind, direction problems)
  int unknowns = 0;
  int rank = 0;
};

}  // namespace

struct Estimator::Impl {
  /// One validated contact set: the contacts and, per sub-model, which of them act on it.
  /// Every buffer has its capacity fixed at setup, so re-planning never allocates.
  struct ContactSet {
    std::vector<Contact> contacts;            ///< capacity: 6 per sub-model
    std::vector<int> first;                   ///< per sub-model: start in `members`
    std::vector<int> count;                   ///< per sub-model: number of contacts
    std::vector<int> unknowns;                ///< per sub-model
    std::vector<int> members;                 ///< contact indices grouped by sub-model
    /// A body between the contacts and the base (compact, for the per-sample loop).
    struct PathBody {
      BodyIndex body = kNone;
      BodyIndex parent = kNone;
      JointIndex joint = kNone;  ///< kNone for a sensor cut
      bool prismatic = false;
    };
    std::vector<PathBody> path;               ///< descending (leaf first)
    std::vector<char> on_path;                ///< scratch, per body

    void Reserve(int nsub, int nbodies) {
      const auto capacity = static_cast<std::size_t>(kMaxUnknowns * nsub);
      contacts.reserve(capacity);
      members.reserve(capacity);
      first.resize(nsub, 0);
      count.resize(nsub, 0);
      unknowns.resize(nsub, 0);
      path.reserve(nbodies);
      on_path.resize(nbodies, 0);
    }
  };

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
  void ReserveAll() {
    for (ContactSet* set : {&active, &scratch, &sample_set}) {
      set->Reserve(nsub, nbodies);
    }
    wrench.reserve(static_cast<std::size_t>(kMaxUnknowns * nsub));
    wrench_base.reserve(static_cast<std::size_t>(kMaxUnknowns * nsub));
  }

  const Model* model;
  Data data;      ///< the per-sample workspace
  Data ref_data;  ///< kinematics at the reference configuration (setup-time rank checks)
  int nq;
  int nbodies;
  int nsub;
  int nsensors;
  std::vector<SubModelPlan> plans;
  /// Per sensor, compact: its measurement frame's body and pose there, and its cut body.
  struct SensorPlan {
    BodyIndex meas_body = 0;
    Transform X_body_meas;
    BodyIndex cut_body = 0;
  };
  std::vector<SensorPlan> sensor_plans;
  ContactSet active;
  ContactSet scratch;   ///< SetContacts validates into this, then swaps
  ContactSet sample_set;  ///< a sample's contacts_override
  ContactQr qr{6, kMaxUnknowns};
  Mat6K A{6, kMaxUnknowns};

  // IMU.
  FrameIndex imu_frame = 0;
  bool imu_at_base = true;
  bool imu_moves = false;        ///< moving joints between the base and the IMU
  Transform X_base_imu;          ///< constant when !imu_moves
  std::vector<BodyIndex> imu_path;  ///< bodies from the base (excluded) to the IMU's, ascending

  // Per sample.
  VecX tau_id, dq, ddq;
  std::vector<Vec6> reading;            ///< preprocessed F/T readings
  std::vector<SensorHealth> health;
  std::vector<Vec6> W_base;  ///< per sensor: the reading at the base origin, base coordinates
  std::vector<Vec6> G_base;  ///< per sensor: f[cut body] (the subtree's need), base coordinates
  /// Per body: the contact wrenches on its subtree, at the base origin, base coordinates.
  std::vector<Vec6> E;
  std::vector<char> bad;                ///< per body: an invalid contact in its subtree
  std::vector<char> submodel_ok;
  std::vector<Vec6> wrench;             ///< per active contact, contact frame
  std::vector<Vec6> wrench_base;        ///< the same at the base origin, base coordinates

  /// Per EstimatorOptions::limbs: the joints' model indices.
  std::vector<std::vector<JointIndex>> limb_joints;

  // Filters.
  std::vector<Vec6> lp_state;
  std::vector<char> lp_started;
  std::vector<double> lp_gain;
  VecX q_prev, dq_filt, ddq_filt;
  bool deriv_started = false;
  double deriv_gain = 1.0;

  // Offset calibration.
  bool calibrating = false;
  std::vector<Contact> calib_condition;
  std::vector<Vec6> calib_sum;
  std::vector<int> calib_count;
  std::vector<SensorHealth> calib_last_health;

  // --- setup helpers -------------------------------------------------------------------------
  [[nodiscard]] std::string SubModelLabel(SubModelIndex s) const;
  [[nodiscard]] std::string ContactLabel(const Contact& c) const;
  [[nodiscard]] std::string Explain(std::span<const Contact> contacts,
                                    const PlanDiagnosis& d) const;

  // --- cycle helpers -------------------------------------------------------------------------
  /// Validates `contacts` at the reference configuration and fills `set`.
  Status Plan(std::span<const Contact> contacts, ContactSet* set, PlanDiagnosis* diag);
  /// Fills A (6 x unknowns) for sub-model s: columns map the contacts' unknowns to a wrench at
  /// the base origin, base coordinates.
  int FillColumns(const Data& d, const ContactSet& set, SubModelIndex s);
  /// EstimatorInput::imu -> base motion. May run one kinematics pass (data).
  BaseMotion BaseFromImu(const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& dq_in,
                         const Eigen::Ref<const VecX>& ddq_in, const BaseMotion& imu);
  /// Health and preprocessed value of sensor i (no filter update).
  SensorHealth Preprocess(const EstimatorOptions& options, const EstimatorInput& in, int i,
                          bool with_offset, Vec6* value) const;
  void Reject(const EstimatorInput& in, EstimatorOutput* out, bool ft_sizes_ok,
              const EstimatorOptions& options) const;
  /// True when out->limbs is shaped like limb_joints (as MakeOutput makes it).
  [[nodiscard]] bool LimbsSized(const EstimatorOutput& out) const;
  /// Copies the whole-body torques, tau_e and validity into out->limbs.
  void FillLimbs(EstimatorOutput* out) const;
};

// ---------------------------------------------------------------------------------------------
// Setup helpers

std::string Estimator::Impl::SubModelLabel(SubModelIndex s) const {
  const SubModel& sm = model->submodels()[s];
  std::vector<const std::string*> links;
  for (BodyIndex b : sm.bodies) {
    for (const std::string& l : model->bodies()[b].links) {
      links.push_back(&l);
    }
  }
  std::ostringstream os;
  os << "sub-model '" << sm.name << "' (links ";
  const std::size_t shown = std::min<std::size_t>(links.size(), 4);
  for (std::size_t i = 0; i < shown; ++i) {
    os << (i ? ", " : "") << *links[i];
  }
  if (links.size() > shown) {
    os << " and " << links.size() - shown << " more";
  }
  os << ")";
  return os.str();
}

std::string Estimator::Impl::ContactLabel(const Contact& c) const {
  std::ostringstream os;
  if (c.frame >= 0 && c.frame < static_cast<FrameIndex>(model->frames().size())) {
    os << model->frames()[c.frame].name;
  } else {
    os << "frame #" << c.frame;
  }
  os << " (" << ToString(c.kind);
  if (c.kind == ContactKind::kForceDirection) {
    os << " [" << c.direction.x() << ", " << c.direction.y() << ", " << c.direction.z() << "]";
  }
  os << ")";
  return os.str();
}

std::string Estimator::Impl::Explain(std::span<const Contact> contacts,
                                     const PlanDiagnosis& d) const {
  std::ostringstream os;
  auto list = [&](SubModelIndex s) {
    std::ostringstream l;
    l << "[";
    bool first = true;
    for (const Contact& c : contacts) {
      if (c.frame >= 0 && c.frame < static_cast<FrameIndex>(model->frames().size()) &&
          model->SubModelOfFrame(c.frame) == s) {
        l << (first ? "" : ", ") << ContactLabel(c);
        first = false;
      }
    }
    l << "]";
    return l.str();
  };
  switch (d.problem) {
    case PlanProblem::kNone:
      return "";
    case PlanProblem::kCapacity:
      os << contacts.size() << " contacts exceed the capacity of " << kMaxUnknowns * nsub
         << " (6 per sub-model)";
      break;
    case PlanProblem::kBadFrame:
      os << "contact #" << d.contact << " has frame index " << contacts[d.contact].frame
         << ", not a frame of " << model->source() << " (0.." << model->frames().size() - 1
         << ")";
      break;
    case PlanProblem::kBadKind:
      os << "contact #" << d.contact << " has an unknown kind";
      break;
    case PlanProblem::kBadDirection:
      os << "contact " << ContactLabel(contacts[d.contact])
         << ": a force_direction contact needs a finite, non-zero direction";
      break;
    case PlanProblem::kTooManyUnknowns:
      os << SubModelLabel(d.submodel) << " has contacts " << list(d.submodel) << " with "
         << d.unknowns
         << " unknowns; one sub-model's wrench balance gives 6 equations, so at most 6 "
            "unknowns (wrench = 6, force = 3, force_direction = 1)";
      break;
    case PlanProblem::kNoContact: {
      const SubModel& sm = model->submodels()[d.submodel];
      os << SubModelLabel(d.submodel) << " has no contact; every sub-model needs one (its "
         << "frames include ";
      const std::size_t shown = std::min<std::size_t>(sm.frames.size(), 4);
      for (std::size_t i = 0; i < shown; ++i) {
        os << (i ? ", " : "") << model->frames()[sm.frames[i]].name;
      }
      os << ")";
      break;
    }
    case PlanProblem::kRankDeficient:
      os << SubModelLabel(d.submodel) << " has contacts " << list(d.submodel) << " with "
         << d.unknowns << " unknowns but rank " << d.rank
         << ": they do not determine the wrenches (e.g. two pure forces leave the force along "
            "the line joining them unknown; two at one point, or a wrench with anything else, "
            "add nothing); choose contacts with independent effects";
      break;
  }
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// Cycle helpers

int Estimator::Impl::FillColumns(const Data& d, const ContactSet& set, SubModelIndex s) {
  const int k = set.unknowns[s];
  A.resize(6, k);
  int col = 0;
  for (int m = 0; m < set.count[s]; ++m) {
    const Contact& c = set.contacts[set.members[set.first[s] + m]];
    const Frame& fr = model->frames()[c.frame];
    const Transform X = d.X_base_body[fr.body] * fr.X_body_frame;
    // A wrench [f; n] at c (c coordinates) is [R f; R n + p x R f] at the base origin.
    const Mat3 PR = Skew(X.p) * X.R;
    switch (c.kind) {
      case ContactKind::kWrench:
        A.block<3, 3>(0, col) = X.R;
        A.block<3, 3>(3, col) = PR;
        A.block<3, 3>(0, col + 3).setZero();
        A.block<3, 3>(3, col + 3) = X.R;
        col += 6;
        break;
      case ContactKind::kForce:
        A.block<3, 3>(0, col) = X.R;
        A.block<3, 3>(3, col) = PR;
        col += 3;
        break;
      case ContactKind::kForceDirection:
        A.block<3, 1>(0, col) = X.R * c.direction;
        A.block<3, 1>(3, col) = PR * c.direction;
        col += 1;
        break;
    }
  }
  return k;
}

Status Estimator::Impl::Plan(std::span<const Contact> contacts, ContactSet* set,
                             PlanDiagnosis* diag) {
  PlanDiagnosis local;
  PlanDiagnosis& dg = diag ? *diag : local;
  dg = PlanDiagnosis{};
  if (contacts.size() > static_cast<std::size_t>(kMaxUnknowns * nsub)) {
    dg.problem = PlanProblem::kCapacity;
    return Status::kBadSize;
  }
  const auto nframes = static_cast<FrameIndex>(model->frames().size());
  std::fill(set->count.begin(), set->count.end(), 0);
  std::fill(set->unknowns.begin(), set->unknowns.end(), 0);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    if (c.frame < 0 || c.frame >= nframes) {
      dg.problem = PlanProblem::kBadFrame;
      dg.contact = static_cast<int>(i);
      return Status::kBadIndex;
    }
    const int u = Unknowns(c.kind);
    if (u == 0) {
      dg.problem = PlanProblem::kBadKind;
      dg.contact = static_cast<int>(i);
      return Status::kBadIndex;
    }
    if (c.kind == ContactKind::kForceDirection &&
        (!c.direction.allFinite() || c.direction.norm() < 1e-9)) {
      dg.problem = PlanProblem::kBadDirection;
      dg.contact = static_cast<int>(i);
      return Status::kIllPosed;
    }
    const SubModelIndex s = model->SubModelOfFrame(c.frame);
    set->count[s] += 1;
    set->unknowns[s] += u;
  }
  for (SubModelIndex s = 0; s < nsub; ++s) {
    if (set->count[s] == 0) {
      dg.problem = PlanProblem::kNoContact;
      dg.submodel = s;
      return Status::kIllPosed;
    }
    if (set->unknowns[s] > kMaxUnknowns) {
      dg.problem = PlanProblem::kTooManyUnknowns;
      dg.submodel = s;
      dg.unknowns = set->unknowns[s];
      return Status::kIllPosed;
    }
  }
  // Group the contacts by sub-model (stable: in the given order within a sub-model).
  int start = 0;
  for (SubModelIndex s = 0; s < nsub; ++s) {
    set->first[s] = start;
    start += set->count[s];
  }
  set->contacts.assign(contacts.begin(), contacts.end());
  set->members.resize(contacts.size());
  std::fill(set->count.begin(), set->count.end(), 0);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const SubModelIndex s = model->SubModelOfFrame(contacts[i].frame);
    set->members[set->first[s] + set->count[s]++] = static_cast<int>(i);
  }
  // Rank at the reference configuration (structural rank; a configuration-dependent
  // singularity is caught per sample).
  for (SubModelIndex s = 0; s < nsub; ++s) {
    const bool single_wrench =
        set->count[s] == 1 &&
        set->contacts[set->members[set->first[s]]].kind == ContactKind::kWrench;
    if (single_wrench) {
      continue;
    }
    const int k = FillColumns(ref_data, *set, s);
    qr.setThreshold(kRankTolerance);
    qr.compute(A);
    const auto rank = static_cast<int>(qr.rank());
    if (rank < k) {
      dg.problem = PlanProblem::kRankDeficient;
      dg.submodel = s;
      dg.unknowns = k;
      dg.rank = rank;
      return Status::kIllPosed;
    }
  }
  // Bodies between the contacts and the base, in descending (leaf-first) order.
  std::fill(set->on_path.begin(), set->on_path.end(), 0);
  for (const Contact& c : set->contacts) {
    for (BodyIndex b = model->frames()[c.frame].body; b > 0 && !set->on_path[b];
         b = model->bodies()[b].parent) {
      set->on_path[b] = 1;
    }
  }
  set->path.clear();
  for (BodyIndex b = nbodies - 1; b > 0; --b) {
    if (set->on_path[b]) {
      const Body& body = model->bodies()[b];
      const bool moving = body.kind == BodyJointKind::kMoving;
      set->path.push_back({b, body.parent, moving ? body.joint : kNone,
                           moving && model->joints()[body.joint].type == JointType::kPrismatic});
    }
  }
  return Status::kOk;
}

BaseMotion Estimator::Impl::BaseFromImu(const Eigen::Ref<const VecX>& q,
                                        const Eigen::Ref<const VecX>& dq_in,
                                        const Eigen::Ref<const VecX>& ddq_in,
                                        const BaseMotion& imu) {
  if (imu_at_base) {
    return imu;
  }
  // R = R_base_imu, r = IMU origin in base coordinates; rel: the IMU's motion relative to the
  // base (base held still, no gravity), in base coordinates.
  Transform X = X_base_imu;
  Vec3 v_rel = Vec3::Zero();
  Vec3 w_rel = Vec3::Zero();
  Vec3 a_rel = Vec3::Zero();
  Vec3 dw_rel = Vec3::Zero();
  if (imu_moves) {
    // Positions, then the twist and (spatial) acceleration relative to a still base along the
    // path only, with the recursion the core's kinematics uses: V = X V_parent + S dq,
    // A = X A_parent + S ddq + V x S dq (body coordinates).
    (void)ForwardKinematics(*model, &data, q);  // inputs checked before
    Vec6 Vb = Vec6::Zero();
    Vec6 Ab = Vec6::Zero();
    for (BodyIndex b : imu_path) {
      const Transform& Xp = data.X_parent_body[b];
      Vb = Xp.MotionToChild(Vb);
      Ab = Xp.MotionToChild(Ab);
      const Body& body = model->bodies()[b];
      if (body.kind == BodyJointKind::kMoving) {
        const Vec6 Sdq = data.S[b] * dq_in[body.joint];
        Ab += data.S[b] * ddq_in[body.joint] + CrossMotion(Vb, Sdq);
        Vb += Sdq;
      }
    }
    const Frame& fr = model->frames()[imu_frame];
    X = data.X_base_body[fr.body] * fr.X_body_frame;
    const Vec6 V = fr.X_body_frame.MotionToChild(Vb);
    Vec6 Acc = fr.X_body_frame.MotionToChild(Ab);
    Acc.head<3>() += V.tail<3>().cross(V.head<3>());  // spatial -> classical
    v_rel = X.R * V.head<3>();
    w_rel = X.R * V.tail<3>();
    a_rel = X.R * Acc.head<3>();
    dw_rel = X.R * Acc.tail<3>();
  }
  const Vec3& r = X.p;
  BaseMotion base;
  base.angular_velocity = X.R * imu.angular_velocity - w_rel;
  const Vec3& w = base.angular_velocity;
  base.angular_acceleration = X.R * imu.angular_acceleration - dw_rel - w.cross(w_rel);
  const Vec3& dw = base.angular_acceleration;
  base.proper_acceleration = X.R * imu.proper_acceleration - a_rel - 2.0 * w.cross(v_rel) -
                             dw.cross(r) - w.cross(w.cross(r));
  return base;
}

SensorHealth Estimator::Impl::Preprocess(const EstimatorOptions& options,
                                         const EstimatorInput& in, int i, bool with_offset,
                                         Vec6* value) const {
  if (!in.ft_length.empty() && in.ft_length[i] != 6) {
    return SensorHealth::kBadSize;
  }
  const Vec6& raw = in.ft[i];
  if (!Finite(raw)) {
    return SensorHealth::kNonFinite;
  }
  const FtPreprocessing* p = options.ft.empty() ? nullptr : &options.ft[i];
  if (p != nullptr && p->use_saturation && (raw.array().abs() >= p->saturation.array()).any()) {
    return SensorHealth::kSaturated;
  }
  if (!in.ft_time.empty() && std::isfinite(in.ft_time[i]) &&
      in.t - in.ft_time[i] > options.stale_after) {
    return SensorHealth::kStale;
  }
  if (p == nullptr) {
    *value = raw;
    return SensorHealth::kOk;
  }
  Vec6 y = p->use_calibration ? Vec6(p->calibration * raw) : raw;
  if (with_offset) {
    y -= p->offset;
  }
  if (!p->temperature_coefficient.isZero(0.0)) {
    const double T = in.ft_temperature.empty() ? std::numeric_limits<double>::quiet_NaN()
                                               : in.ft_temperature[i];
    if (!std::isfinite(T)) {
      return SensorHealth::kNonFinite;
    }
    y -= p->temperature_coefficient * (T - p->reference_temperature);
  }
  *value = y;
  return SensorHealth::kOk;
}

void Estimator::Impl::Reject(const EstimatorInput& in, EstimatorOutput* out, bool ft_sizes_ok,
                             const EstimatorOptions& options) const {
  out->joint_torques.setZero();
  out->external_joint_torques.setZero();
  for (Vec6& w : out->contact_wrenches) {
    w.setZero();
  }
  for (int i = 0; i < nsensors; ++i) {
    Vec6 unused;
    out->sensor_health[i] =
        ft_sizes_ok ? Preprocess(options, in, i, true, &unused) : SensorHealth::kBadSize;
  }
  std::fill(out->submodel_valid.begin(), out->submodel_valid.end(), false);
  std::fill(out->submodel_health.begin(), out->submodel_health.end(), SubModelHealth::kRejected);
  std::fill(out->joint_valid.begin(), out->joint_valid.end(), false);
  FillLimbs(out);
}

bool Estimator::Impl::LimbsSized(const EstimatorOutput& out) const {
  if (out.limbs.size() != limb_joints.size()) {
    return false;
  }
  for (std::size_t l = 0; l < limb_joints.size(); ++l) {
    const LimbOutput& limb = out.limbs[l];
    const auto n = static_cast<Eigen::Index>(limb_joints[l].size());
    if (limb.joints.size() != limb_joints[l].size() || limb.joint_torques.size() != n ||
        limb.external_joint_torques.size() != n ||
        limb.joint_valid.size() != limb_joints[l].size()) {
      return false;
    }
  }
  return true;
}

void Estimator::Impl::FillLimbs(EstimatorOutput* out) const {
  for (std::size_t l = 0; l < limb_joints.size(); ++l) {
    LimbOutput& limb = out->limbs[l];
    const std::vector<JointIndex>& joints = limb_joints[l];
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const JointIndex j = joints[i];
      const auto k = static_cast<Eigen::Index>(i);
      limb.joint_torques[k] = out->joint_torques[j];
      limb.external_joint_torques[k] = out->external_joint_torques[j];
      limb.joint_valid[i] = out->joint_valid[j];
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Estimator

Estimator::Estimator(const Model& model, EstimatorOptions options)
    : model_(&model), options_(std::move(options)), impl_(std::make_unique<Impl>(model)) {
  Impl& m = *impl_;
  const int nsensors = m.nsensors;
  std::vector<std::string> problems;
  auto where = [&]() { return "estimator (" + model.source() + "): "; };

  if (!options_.ft.empty() && static_cast<int>(options_.ft.size()) != nsensors) {
    problems.push_back(where() + "options.ft has " + std::to_string(options_.ft.size()) +
                       " entries; expected 0 or one per selected sensor (" +
                       std::to_string(nsensors) + ")");
  }
  for (std::size_t i = 0; i < options_.ft.size() && static_cast<int>(i) < nsensors; ++i) {
    const FtPreprocessing& p = options_.ft[i];
    const std::string& name = model.sensors()[i].name;
    if (!p.calibration.allFinite() || !p.offset.allFinite() ||
        !p.temperature_coefficient.allFinite() || !std::isfinite(p.reference_temperature) ||
        p.saturation.hasNaN()) {
      problems.push_back(where() + "sensor '" + name + "': non-finite preprocessing value");
    }
    if (!(p.lowpass_cutoff_hz >= 0.0)) {
      problems.push_back(where() + "sensor '" + name + "': lowpass_cutoff_hz must be >= 0");
    }
    if (p.use_saturation && (p.saturation.array() <= 0.0).any()) {
      problems.push_back(where() + "sensor '" + name + "': saturation limits must be > 0");
    }
  }
  if (!(options_.sample_period > 0.0) || !std::isfinite(options_.sample_period)) {
    problems.push_back(where() + "sample_period must be > 0 s");
  }
  if (!(options_.derivative_cutoff_hz >= 0.0) || !std::isfinite(options_.derivative_cutoff_hz)) {
    problems.push_back(where() + "derivative_cutoff_hz must be >= 0 (0: unfiltered)");
  }
  if (!(options_.stale_after >= 0.0)) {
    problems.push_back(where() + "stale_after must be >= 0 s");
  }
  const auto nframes = static_cast<FrameIndex>(model.frames().size());
  if (options_.imu_frame != kNone && (options_.imu_frame < 0 || options_.imu_frame >= nframes)) {
    problems.push_back(where() + "imu_frame index " + std::to_string(options_.imu_frame) +
                       " is not a frame (0.." + std::to_string(nframes - 1) + ")");
  }
  m.limb_joints = ResolveLimbs(model, options_.limbs, where(), &problems);
  ThrowIfAny(problems);

  // Sub-model plans.
  m.plans.resize(m.nsub);
  for (SubModelIndex s = 0; s < m.nsub; ++s) {
    const SubModel& sm = model.submodels()[s];
    Impl::SubModelPlan& plan = m.plans[s];
    plan.root = sm.bodies.front();
    for (const SubModel::Boundary& bound : sm.sensors) {
      const FtSensor& sensor = model.sensors()[bound.sensor];
      const bool child_to_parent = sensor.direction == FtDirection::kChildToParent;
      // child_to_parent: the reading is what the child exerts on the parent. The parent side
      // feels +reading from the child; the child side feels -reading from the parent.
      const double sign = (bound.on_child_side == child_to_parent) ? -1.0 : 1.0;
      plan.sensors.push_back({bound.sensor, sign});
      if (sensor.body == plan.root) {
        plan.above = bound.sensor;
      } else {
        plan.below.push_back(bound.sensor);
      }
    }
  }

  for (const FtSensor& sensor : model.sensors()) {
    const Frame& meas = model.frames()[sensor.frame];
    m.sensor_plans.push_back({meas.body, meas.X_body_frame, sensor.body});
  }

  // Reference configuration for structural rank checks: a generic, deterministic q.
  VecX q_ref(m.nq);
  for (JointIndex j = 0; j < m.nq; ++j) {
    const Joint& joint = model.joints()[j];
    const double frac = 0.2 + 0.6 * std::fmod(0.6180339887498949 * (j + 1), 1.0);
    q_ref[j] = (joint.has_position_limits && joint.upper > joint.lower)
                   ? joint.lower + frac * (joint.upper - joint.lower)
                   : 0.7 * std::sin(1.3 * (j + 1));
  }
  (void)ForwardKinematics(model, &m.ref_data, q_ref);

  // IMU.
  m.imu_frame = options_.imu_frame == kNone ? 0 : options_.imu_frame;
  m.imu_at_base = m.imu_frame == 0;
  if (!m.imu_at_base) {
    for (BodyIndex b = model.frames()[m.imu_frame].body; b > 0; b = model.bodies()[b].parent) {
      m.imu_moves = m.imu_moves || model.bodies()[b].kind == BodyJointKind::kMoving;
      m.imu_path.insert(m.imu_path.begin(), b);
    }
    m.X_base_imu = FramePose(model, m.ref_data, m.imu_frame);  // constant when !imu_moves
  }

  // Buffers.
  m.tau_id = VecX::Zero(m.nq);
  m.dq = VecX::Zero(m.nq);
  m.ddq = VecX::Zero(m.nq);
  m.reading.assign(nsensors, Vec6::Zero());
  m.health.assign(nsensors, SensorHealth::kOk);
  m.W_base.assign(nsensors, Vec6::Zero());
  m.G_base.assign(nsensors, Vec6::Zero());
  m.E.assign(m.nbodies, Vec6::Zero());
  m.bad.assign(m.nbodies, 0);
  m.submodel_ok.assign(m.nsub, 1);
  m.lp_state.assign(nsensors, Vec6::Zero());
  m.lp_started.assign(nsensors, 0);
  m.lp_gain.assign(nsensors, 1.0);
  for (std::size_t i = 0; i < options_.ft.size(); ++i) {
    m.lp_gain[i] = LowpassGain(options_.ft[i].lowpass_cutoff_hz, options_.sample_period);
  }
  m.q_prev = VecX::Zero(m.nq);
  m.dq_filt = VecX::Zero(m.nq);
  m.ddq_filt = VecX::Zero(m.nq);
  m.deriv_gain = LowpassGain(options_.derivative_cutoff_hz, options_.sample_period);
  m.ReserveAll();

  // Contacts.
  std::vector<Contact> contacts = options_.contacts;
  if (contacts.empty()) {
    if (options_.default_contact_frames.empty()) {
      std::string msg = where() +
                        "no contacts: set contacts or default_contact_frames, one frame per "
                        "sub-model; the sub-models are:";
      for (SubModelIndex s = 0; s < m.nsub; ++s) {
        msg += "\n  " + m.SubModelLabel(s);
      }
      throw EstimatorError(msg);
    }
    std::vector<FrameIndex> chosen(m.nsub, kNone);
    for (const std::string& name : options_.default_contact_frames) {
      const auto f = model.FindFrame(name);
      if (!f) {
        problems.push_back(where() + "default contact frame '" + name +
                           "' is not a link or frame of the model");
        continue;
      }
      const SubModelIndex s = model.SubModelOfFrame(*f);
      if (chosen[s] != kNone) {
        problems.push_back(where() + m.SubModelLabel(s) + " has two contact frames, '" +
                           model.frames()[chosen[s]].name + "' and '" + name +
                           "'; give exactly one per sub-model");
        continue;
      }
      chosen[s] = *f;
      contacts.push_back(Contact{*f, ContactKind::kWrench, Vec3::UnitZ()});
    }
    for (SubModelIndex s = 0; s < m.nsub; ++s) {
      if (chosen[s] == kNone) {
        problems.push_back(where() + m.SubModelLabel(s) +
                           " has no contact frame in default_contact_frames; name one of its "
                           "frames (e.g. '" +
                           model.bodies()[model.submodels()[s].bodies.back()].name + "')");
      }
    }
    ThrowIfAny(problems);
  }
  PlanDiagnosis diag;
  if (m.Plan(contacts, &m.active, &diag) != Status::kOk) {
    throw EstimatorError(where() + m.Explain(contacts, diag));
  }
}

Estimator::Estimator(const Estimator& other)
    : model_(other.model_),
      options_(other.options_),
      impl_(std::make_unique<Impl>(*other.impl_)) {
  impl_->ReserveAll();
}

Estimator& Estimator::operator=(const Estimator& other) {
  if (this != &other) {
    model_ = other.model_;
    options_ = other.options_;
    impl_ = std::make_unique<Impl>(*other.impl_);
    impl_->ReserveAll();
  }
  return *this;
}

Estimator::Estimator(Estimator&& other) noexcept = default;
Estimator& Estimator::operator=(Estimator&& other) noexcept = default;
Estimator::~Estimator() = default;

EstimatorInput Estimator::MakeInput() const {
  const Impl& m = *impl_;
  EstimatorInput in;
  in.q = VecX::Zero(m.nq);
  in.dq = VecX::Zero(m.nq);
  in.ddq = VecX::Zero(m.nq);
  in.ft.assign(m.nsensors, Vec6::Zero());
  in.ft_time.assign(m.nsensors, std::numeric_limits<double>::quiet_NaN());
  in.ft_temperature.assign(m.nsensors, 25.0);
  for (std::size_t i = 0; i < options_.ft.size(); ++i) {
    in.ft_temperature[i] = options_.ft[i].reference_temperature;
  }
  in.ft_length.assign(m.nsensors, 6);
  return in;
}

EstimatorOutput Estimator::MakeOutput() const {
  const Impl& m = *impl_;
  EstimatorOutput out;
  out.joint_torques = VecX::Zero(m.nq);
  out.external_joint_torques = VecX::Zero(m.nq);
  const auto capacity = static_cast<std::size_t>(kMaxUnknowns * m.nsub);
  out.contact_wrenches.reserve(capacity);
  out.contacts.reserve(capacity);
  out.contacts.assign(m.active.contacts.begin(), m.active.contacts.end());
  out.contact_wrenches.assign(out.contacts.size(), Vec6::Zero());
  out.sensor_health.assign(m.nsensors, SensorHealth::kOk);
  out.submodel_valid.assign(m.nsub, false);
  out.submodel_health.assign(m.nsub, SubModelHealth::kRejected);
  out.joint_valid.assign(m.nq, false);
  out.dq = VecX::Zero(m.nq);
  out.ddq = VecX::Zero(m.nq);
  out.limbs.resize(m.limb_joints.size());
  for (std::size_t l = 0; l < m.limb_joints.size(); ++l) {
    LimbOutput& limb = out.limbs[l];
    const std::vector<JointIndex>& joints = m.limb_joints[l];
    const auto n = static_cast<Eigen::Index>(joints.size());
    limb.name = options_.limbs[l].name;
    limb.joints = joints;
    limb.joint_torques = VecX::Zero(n);
    limb.external_joint_torques = VecX::Zero(n);
    limb.joint_valid.assign(joints.size(), false);
  }
  return out;
}

Status Estimator::SetContacts(std::span<const Contact> contacts) {
  Impl& m = *impl_;
  const Status s = m.Plan(contacts, &m.scratch, nullptr);
  if (s != Status::kOk) {
    return s;
  }
  std::swap(m.active, m.scratch);
  return Status::kOk;
}

void Estimator::SetContactFrames(const std::vector<std::string>& frames) {
  std::vector<Contact> contacts;
  for (const std::string& name : frames) {
    const auto f = model_->FindFrame(name);
    if (!f) {
      throw EstimatorError("estimator contacts: '" + name + "' is not a link or frame of " +
                           model_->source());
    }
    contacts.push_back(Contact{*f, ContactKind::kWrench, Vec3::UnitZ()});
  }
  Impl& m = *impl_;
  PlanDiagnosis diag;
  if (m.Plan(contacts, &m.scratch, &diag) != Status::kOk) {
    throw EstimatorError("estimator contacts: " + m.Explain(contacts, diag));
  }
  std::swap(m.active, m.scratch);
}

std::string Estimator::CheckContacts(std::span<const Contact> contacts) const {
  // Plan on a copy of the scratch set so this stays const.
  Impl probe_owner = *impl_;
  probe_owner.ReserveAll();
  PlanDiagnosis diag;
  if (probe_owner.Plan(contacts, &probe_owner.scratch, &diag) == Status::kOk) {
    return "";
  }
  return "estimator contacts: " + probe_owner.Explain(contacts, diag);
}

std::span<const Contact> Estimator::contacts() const { return impl_->active.contacts; }


void Estimator::ResetFilters() {
  Impl& m = *impl_;
  std::fill(m.lp_started.begin(), m.lp_started.end(), 0);
  m.deriv_started = false;
}

Status Estimator::Estimate(const EstimatorInput& in, EstimatorOutput* out) {
  Impl& m = *impl_;
  const Model& model = *model_;
  const int nq = m.nq;
  const int ns = m.nsensors;
  if (out == nullptr || out->joint_torques.size() != nq ||
      out->external_joint_torques.size() != nq || static_cast<int>(out->sensor_health.size()) != ns ||
      static_cast<int>(out->submodel_valid.size()) != m.nsub ||
      static_cast<int>(out->submodel_health.size()) != m.nsub ||
      static_cast<int>(out->joint_valid.size()) != nq || out->dq.size() != nq ||
      out->ddq.size() != nq || !m.LimbsSized(*out)) {
    return Status::kBadSize;  // not made by MakeOutput: nothing written
  }
  out->t = in.t;
  const bool estimate_derivatives = options_.derivatives == DerivativeSource::kEstimate;

  // --- 1. inputs -----------------------------------------------------------------------------
  const bool ft_sizes_ok =
      static_cast<int>(in.ft.size()) == ns &&
      (in.ft_time.empty() || static_cast<int>(in.ft_time.size()) == ns) &&
      (in.ft_temperature.empty() || static_cast<int>(in.ft_temperature.size()) == ns) &&
      (in.ft_length.empty() || static_cast<int>(in.ft_length.size()) == ns);
  const bool sizes_ok = in.q.size() == nq &&
                        (estimate_derivatives || (in.dq.size() == nq && in.ddq.size() == nq));
  if (!sizes_ok || !ft_sizes_ok) {
    m.Reject(in, out, ft_sizes_ok, options_);
    return Status::kBadSize;
  }
  const bool finite = std::isfinite(in.t) && Finite(in.q) &&
                      (estimate_derivatives || (Finite(in.dq) && Finite(in.ddq))) &&
                      Finite(in.imu.proper_acceleration) && Finite(in.imu.angular_velocity) &&
                      Finite(in.imu.angular_acceleration);
  if (!finite) {
    m.Reject(in, out, ft_sizes_ok, options_);
    return Status::kNonFinite;
  }
  const Impl::ContactSet* set = &m.active;
  if (!in.contacts_override.empty()) {
    const Status s = m.Plan(in.contacts_override, &m.sample_set, nullptr);
    if (s != Status::kOk) {
      m.Reject(in, out, ft_sizes_ok, options_);
      return s;
    }
    set = &m.sample_set;
  }
  if (out->contacts.capacity() < set->contacts.size() ||
      out->contact_wrenches.capacity() < set->contacts.size()) {
    // A copied EstimatorOutput keeps only the capacity of its contents (MakeOutput reserves 6
    // per sub-model); growing it here would allocate.
    m.Reject(in, out, ft_sizes_ok, options_);
    return Status::kBadSize;
  }

  // --- 2. derivatives --------------------------------------------------------------------------
  if (estimate_derivatives) {
    const double T = options_.sample_period;
    const double g = m.deriv_gain;
    if (!m.deriv_started) {
      m.q_prev = in.q;
      m.dq_filt.setZero();
      m.ddq_filt.setZero();
      m.deriv_started = true;
    } else {
      for (int j = 0; j < nq; ++j) {
        const double v = (in.q[j] - m.q_prev[j]) / T;
        const double dq_new = m.dq_filt[j] + g * (v - m.dq_filt[j]);
        const double a = (dq_new - m.dq_filt[j]) / T;
        m.ddq_filt[j] += g * (a - m.ddq_filt[j]);
        m.dq_filt[j] = dq_new;
      }
      m.q_prev = in.q;
    }
  }
  const Eigen::Ref<const VecX> dq = estimate_derivatives ? m.dq_filt : in.dq;
  const Eigen::Ref<const VecX> ddq = estimate_derivatives ? m.ddq_filt : in.ddq;
  out->dq = dq;
  out->ddq = ddq;

  // --- 3-4. base motion, kinematics, inertial wrenches ----------------------------------------
  out->base = m.BaseFromImu(in.q, dq, ddq, in.imu);
  if (!Finite(out->base.proper_acceleration) || !Finite(out->base.angular_velocity) ||
      !Finite(out->base.angular_acceleration)) {
    m.Reject(in, out, ft_sizes_ok, options_);
    return Status::kNonFinite;
  }
  const Status rs = Rnea(model, &m.data, in.q, dq, ddq, out->base, {}, m.tau_id);
  if (rs != Status::kOk) {
    m.Reject(in, out, ft_sizes_ok, options_);
    return rs;
  }
  const Data& d = m.data;

  // --- F/T preprocessing and health -----------------------------------------------------------
  for (int i = 0; i < ns; ++i) {
    Vec6 value;
    const SensorHealth h = m.Preprocess(options_, in, i, true, &value);
    m.health[i] = h;
    out->sensor_health[i] = h;
    if (h != SensorHealth::kOk) {
      m.lp_started[i] = 0;  // restart the low-pass from the next valid reading
      continue;
    }
    if (m.lp_gain[i] < 1.0) {
      if (!m.lp_started[i]) {
        m.lp_state[i] = value;
        m.lp_started[i] = 1;
      } else {
        m.lp_state[i] += m.lp_gain[i] * (value - m.lp_state[i]);
      }
      value = m.lp_state[i];
    }
    m.reading[i] = value;
    const Impl::SensorPlan& sp = m.sensor_plans[i];
    m.W_base[i] = ForceUp(d.X_base_body[sp.meas_body], ForceUp(sp.X_body_meas, value));
  }
  for (int i = 0; i < ns; ++i) {
    const BodyIndex k = m.sensor_plans[i].cut_body;
    m.G_base[i] = ForceUp(d.X_base_body[k], d.f[k]);
  }

  // --- 5. per sub-model balance ---------------------------------------------------------------
  const std::size_t ncontacts = set->contacts.size();
  m.wrench.resize(ncontacts);
  m.wrench_base.resize(ncontacts);
  for (SubModelIndex s = 0; s < m.nsub; ++s) {
    const Impl::SubModelPlan& plan = m.plans[s];
    bool ok = true;
    for (const auto& bound : plan.sensors) {
      ok = ok && m.health[bound.sensor] == SensorHealth::kOk;
    }
    SubModelHealth sh = ok ? SubModelHealth::kOk : SubModelHealth::kInvalidSensor;
    const int first = set->first[s];
    const int count = set->count[s];
    if (ok) {
      // H_s, the wrench the piece's motion and gravity need (at the base origin, base
      // coordinates): its subtree's need minus that of the subtrees beyond its lower sensors.
      Vec6 b = plan.above == kNone ? d.f[0] : m.G_base[plan.above];
      for (SensorIndex k : plan.below) {
        b -= m.G_base[k];
      }
      // Minus what the neighbours exert through the sensors.
      for (const auto& bound : plan.sensors) {
        b -= bound.sign * m.W_base[bound.sensor];
      }
      const Contact& c0 = set->contacts[set->members[first]];
      if (count == 1 && c0.kind == ContactKind::kWrench) {
        const Frame& fr = model.frames()[c0.frame];
        m.wrench[set->members[first]] =
            ForceDown(fr.X_body_frame, ForceDown(d.X_base_body[fr.body], b));
        m.wrench_base[set->members[first]] = b;
      } else {
        const int k = m.FillColumns(d, *set, s);
        m.qr.setThreshold(kRankTolerance);
        m.qr.compute(m.A);
        if (m.qr.rank() < k) {
          ok = false;
          sh = SubModelHealth::kSingular;
        } else {
          const VecK x = m.qr.solve(b);
          int at = 0;
          for (int i = 0; i < count; ++i) {
            const int ci = set->members[first + i];
            const Contact& c = set->contacts[ci];
            Vec6& F = m.wrench[ci];
            const int u = Unknowns(c.kind);
            m.wrench_base[ci].noalias() = m.A.middleCols(at, u) * x.segment(at, u);
            switch (c.kind) {
              case ContactKind::kWrench:
                F = x.segment<6>(at);
                at += 6;
                break;
              case ContactKind::kForce:
                F.head<3>() = x.segment<3>(at);
                F.tail<3>().setZero();
                at += 3;
                break;
              case ContactKind::kForceDirection:
                F.head<3>() = x[at] * c.direction;
                F.tail<3>().setZero();
                at += 1;
                break;
            }
          }
        }
      }
    }
    if (!ok) {
      for (int i = 0; i < count; ++i) {
        m.wrench[set->members[first + i]].setZero();
        m.wrench_base[set->members[first + i]].setZero();
      }
    }
    m.submodel_ok[s] = ok ? 1 : 0;
    out->submodel_valid[s] = ok;
    out->submodel_health[s] = sh;
  }

  // --- 6. tau_e and joint torques -------------------------------------------------------------
  out->contacts.assign(set->contacts.begin(), set->contacts.end());
  out->contact_wrenches.assign(m.wrench.begin(), m.wrench.end());
  out->external_joint_torques.setZero();
  out->joint_torques = m.tau_id;
  std::fill(out->joint_valid.begin(), out->joint_valid.end(), true);
  // E and bad are all zero between samples (each entry is cleared once propagated).
  for (std::size_t c = 0; c < ncontacts; ++c) {
    const Frame& fr = model.frames()[set->contacts[c].frame];
    m.E[fr.body] += m.wrench_base[c];
    if (!m.submodel_ok[model.bodies()[fr.body].submodel]) {
      m.bad[fr.body] = 1;
    }
  }
  for (const auto& pb : set->path) {
    const BodyIndex b = pb.body;
    if (pb.joint != kNone) {
      const JointIndex j = pb.joint;
      if (m.bad[b]) {
        out->external_joint_torques[j] = 0.0;
        out->joint_torques[j] = 0.0;
        out->joint_valid[j] = false;
      } else {
        // S_j . (E at b's origin in b's coordinates); the joint axis is b's +z (model.hpp).
        const Transform& X = d.X_base_body[b];
        const auto f = m.E[b].head<3>();
        const double te = pb.prismatic ? X.R.col(2).dot(f)
                                       : X.R.col(2).dot(m.E[b].tail<3>() - X.p.cross(f));
        out->external_joint_torques[j] = te;
        out->joint_torques[j] = m.tau_id[j] - te;
      }
    }
    m.E[pb.parent] += m.E[b];
    m.bad[pb.parent] = static_cast<char>(m.bad[pb.parent] | m.bad[b]);
    m.E[b].setZero();
    m.bad[b] = 0;
  }
  m.E[0].setZero();
  m.bad[0] = 0;
  m.FillLimbs(out);
  return Status::kOk;
}

// ---------------------------------------------------------------------------------------------
// Offset calibration (setup-time)

void Estimator::BeginOffsetCalibration(std::span<const Contact> condition) {
  Impl& m = *impl_;
  std::vector<Contact> cond(condition.begin(), condition.end());
  if (cond.empty()) {
    cond.push_back(Contact{0, ContactKind::kWrench, Vec3::UnitZ()});
  }
  const auto nframes = static_cast<FrameIndex>(model_->frames().size());
  int unknowns = 0;
  for (const Contact& c : cond) {
    if (c.frame < 0 || c.frame >= nframes) {
      throw EstimatorError("offset calibration: contact frame index " + std::to_string(c.frame) +
                           " is not a frame of " + model_->source());
    }
    if (c.kind == ContactKind::kForceDirection &&
        (!c.direction.allFinite() || c.direction.norm() < 1e-9)) {
      throw EstimatorError("offset calibration: contact " + m.ContactLabel(c) +
                           " needs a finite, non-zero direction");
    }
    unknowns += Unknowns(c.kind);
  }
  // Whole-body rank at the reference configuration.
  const Eigen::CompleteOrthogonalDecomposition<MatX> cod =
      WholeBodyBalance(*model_, m.ref_data, cond, unknowns);
  const auto rank = static_cast<int>(cod.rank());
  if (rank < std::min(unknowns, 6)) {
    std::string labels;
    for (const Contact& c : cond) {
      labels += (labels.empty() ? "" : ", ") + m.ContactLabel(c);
    }
    throw EstimatorError("offset calibration: the condition [" + labels + "] has " +
                         std::to_string(unknowns) + " unknowns but rank " + std::to_string(rank) +
                         "; the whole-body balance cannot determine its wrenches");
  }
  m.calibrating = true;
  m.calib_condition = std::move(cond);
  m.calib_sum.assign(m.nsensors, Vec6::Zero());
  m.calib_count.assign(m.nsensors, 0);
  m.calib_last_health.assign(m.nsensors, SensorHealth::kOk);
}

Status Estimator::AddCalibrationSample(const EstimatorInput& in) {
  Impl& m = *impl_;
  if (!m.calibrating) {
    return Status::kNotComputed;
  }
  const Model& model = *model_;
  const int nq = m.nq;
  if (in.q.size() != nq || in.dq.size() != nq || in.ddq.size() != nq ||
      static_cast<int>(in.ft.size()) != m.nsensors ||
      (!in.ft_time.empty() && static_cast<int>(in.ft_time.size()) != m.nsensors) ||
      (!in.ft_temperature.empty() && static_cast<int>(in.ft_temperature.size()) != m.nsensors) ||
      (!in.ft_length.empty() && static_cast<int>(in.ft_length.size()) != m.nsensors)) {
    return Status::kBadSize;
  }
  if (!std::isfinite(in.t) || !in.q.allFinite() || !in.dq.allFinite() || !in.ddq.allFinite() ||
      !in.imu.proper_acceleration.allFinite() || !in.imu.angular_velocity.allFinite() ||
      !in.imu.angular_acceleration.allFinite()) {
    return Status::kNonFinite;
  }
  const BaseMotion base = m.BaseFromImu(in.q, in.dq, in.ddq, in.imu);
  VecX tau(nq);
  Data& d = m.data;
  if (const Status s = Rnea(model, &d, in.q, in.dq, in.ddq, base, {}, tau); s != Status::kOk) {
    return s;
  }
  // The condition's wrenches from the whole-body balance: sum_c X_0c^* F_c = base wrench.
  int unknowns = 0;
  for (const Contact& c : m.calib_condition) {
    unknowns += Unknowns(c.kind);
  }
  const Eigen::CompleteOrthogonalDecomposition<MatX> cod =
      WholeBodyBalance(model, d, m.calib_condition, unknowns);
  if (cod.rank() < std::min(unknowns, 6)) {
    return Status::kIllPosed;
  }
  const VecX x = cod.solve(VecX(d.base_wrench));
  std::vector<ExternalWrench> external;
  int col = 0;
  for (const Contact& c : m.calib_condition) {
    ExternalWrench e;
    e.frame = c.frame;
    switch (c.kind) {
      case ContactKind::kWrench:
        e.F_frame = x.segment<6>(col);
        break;
      case ContactKind::kForce:
        e.F_frame.head<3>() = x.segment<3>(col);
        break;
      case ContactKind::kForceDirection:
        e.F_frame.head<3>() = x[col] * c.direction;
        break;
    }
    col += Unknowns(c.kind);
    external.push_back(e);
  }
  if (const Status s = Rnea(model, &d, in.q, in.dq, in.ddq, base, external, tau);
      s != Status::kOk) {
    return s;
  }
  for (int i = 0; i < m.nsensors; ++i) {
    Vec6 measured;
    const SensorHealth h = m.Preprocess(options_, in, i, /*with_offset=*/false, &measured);
    m.calib_last_health[i] = h;
    if (h != SensorHealth::kOk) {
      continue;
    }
    Vec6 predicted;
    (void)SensorWrench(model, d, i, &predicted);
    m.calib_sum[i] += measured - predicted;
    m.calib_count[i] += 1;
  }
  return Status::kOk;
}

std::vector<Vec6> Estimator::FinishOffsetCalibration() {
  Impl& m = *impl_;
  if (!m.calibrating) {
    throw EstimatorError("offset calibration: FinishOffsetCalibration without "
                         "BeginOffsetCalibration");
  }
  std::string missing;
  for (int i = 0; i < m.nsensors; ++i) {
    if (m.calib_count[i] == 0) {
      missing += (missing.empty() ? "" : ", ") + model_->sensors()[i].name + " (last: " +
                 std::string(ToString(m.calib_last_health[i])) + ")";
    }
  }
  if (!missing.empty()) {
    throw EstimatorError("offset calibration: no valid sample for sensor(s) " + missing);
  }
  std::vector<Vec6> offsets(m.nsensors);
  for (int i = 0; i < m.nsensors; ++i) {
    offsets[i] = m.calib_sum[i] / m.calib_count[i];
  }
  m.calibrating = false;
  SetOffsets(offsets);
  return offsets;
}

std::vector<Vec6> Estimator::offsets() const {
  std::vector<Vec6> out(impl_->nsensors, Vec6::Zero());
  for (std::size_t i = 0; i < options_.ft.size(); ++i) {
    out[i] = options_.ft[i].offset;
  }
  return out;
}

void Estimator::SetOffsets(std::span<const Vec6> offsets) {
  const int ns = impl_->nsensors;
  if (static_cast<int>(offsets.size()) != ns) {
    throw EstimatorError("estimator offsets: got " + std::to_string(offsets.size()) +
                         " offsets, expected one per selected sensor (" + std::to_string(ns) +
                         ")");
  }
  for (int i = 0; i < ns; ++i) {
    if (!offsets[i].allFinite()) {
      throw EstimatorError("estimator offsets: sensor '" + model_->sensors()[i].name +
                           "' has a non-finite offset");
    }
  }
  if (options_.ft.empty()) {
    options_.ft.assign(ns, FtPreprocessing{});
  }
  for (int i = 0; i < ns; ++i) {
    options_.ft[i].offset = offsets[i];
  }
}

}  // namespace wbe::core
