// The whole-body estimator (see docs/estimator.md for the method and every convention).
// Contact sets: contact_planning.cpp; F/T preprocessing and the filters: ft_preprocessing.cpp;
// offset calibration: offset_calibration.cpp. The workspace: estimator_impl.hpp.
//
// Per sample (cycle, no allocation), Estimate calls one function per step:
//   1. CheckSample: sizes, finiteness, the contact set (or the sample's override) validated;
//   2. dq, ddq from the input or the derivative filter;
//   3. BaseFromImu: the IMU reading moved to the base (one extra kinematics pass only when
//      joints lie between the base and the IMU);
//   4. one RNEA with no external wrench: every body's inertial wrench h_b = I A + V x* I V,
//      accumulated into subtree sums G_b (Data::f), and the no-contact torques tau_id;
//   5. PreprocessSensors: F/T health and preprocessing, readings moved to the base;
//   6. per sub-model s, everything at the base origin in base coordinates:
//      SubModelResidual (eq. 5-6): F_e = H_s - sum_{bounding sensors} sign X^* y, with
//        H_s = sum_{b in s} X_0b^* h_b = X_0r^* G_r - sum_k X_0k^* G_k over the cut bodies k
//        just below s (the parts beyond s removed);
//      SolveContacts (eq. 7-8): F_e = sum_{contacts c of s} X_0c^* F_c solved for the F_c;
//   7. ProjectOnJoints (eq. 9): tau_e = sum_c J_c^T F_c by summing the contact wrenches (base
//      frame) towards the base along their paths, tau_e[j] = axis_j . (wrench at joint j);
//   8. JointTorques: tau_id - tau_e (= RNEA with the contacts applied); FillLimbs.

#include "wbe/core/estimator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "estimator_impl.hpp"

namespace wbe::core {

// ToString of ContactKind, SensorHealth and SubModelHealth: core/src/wire_names.cpp.

namespace {

using detail::ContactSet;
using detail::Finite;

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

}  // namespace

void Estimator::Impl::ReserveAll() {
  for (ContactSet* set : {&active, &scratch, &sample_set}) {
    set->Reserve(nsub, nbodies);
  }
  wrench.reserve(static_cast<std::size_t>(detail::kMaxUnknowns * nsub));
  wrench_base.reserve(static_cast<std::size_t>(detail::kMaxUnknowns * nsub));
}

// ---------------------------------------------------------------------------------------------
// Cycle: the steps of Estimate

Status Estimator::Impl::CheckSample(const EstimatorOptions& options, const EstimatorInput& in,
                                    EstimatorOutput* out, const ContactSet** set) {
  const bool estimate_derivatives = options.derivatives == DerivativeSource::kEstimate;
  const bool ft_sizes_ok = detail::FtSizesOk(in, nsensors);
  const bool sizes_ok = in.q.size() == nq &&
                        (estimate_derivatives || (in.dq.size() == nq && in.ddq.size() == nq));
  if (!sizes_ok || !ft_sizes_ok) {
    Reject(in, out, ft_sizes_ok, options);
    return Status::kBadSize;
  }
  const bool finite = std::isfinite(in.t) && Finite(in.q) &&
                      (estimate_derivatives || (Finite(in.dq) && Finite(in.ddq))) &&
                      Finite(in.imu);
  if (!finite) {
    Reject(in, out, ft_sizes_ok, options);
    return Status::kNonFinite;
  }
  *set = &active;
  if (!in.contacts_override.empty()) {
    const Status s =
        detail::PlanContacts(*model, ref_data, in.contacts_override, &sample_set, &solver, nullptr);
    if (s != Status::kOk) {
      Reject(in, out, ft_sizes_ok, options);
      return s;
    }
    *set = &sample_set;
  }
  if (out->contacts.capacity() < (*set)->contacts.size() ||
      out->contact_wrenches.capacity() < (*set)->contacts.size()) {
    // A copied EstimatorOutput keeps only the capacity of its contents (MakeOutput reserves 6
    // per sub-model); growing it here would allocate.
    Reject(in, out, ft_sizes_ok, options);
    return Status::kBadSize;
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

void Estimator::Impl::PreprocessSensors(const EstimatorOptions& options,
                                        const EstimatorInput& in, EstimatorOutput* out) {
  for (int i = 0; i < nsensors; ++i) {
    Vec6 value;
    const SensorHealth h = detail::PreprocessFt(options, in, i, true, &value);
    health[i] = h;
    out->sensor_health[i] = h;
    if (h != SensorHealth::kOk) {
      ft_lowpass.Restart(i);  // restart the low-pass from the next valid reading
      continue;
    }
    value = ft_lowpass.Step(i, value);
    const SensorPlan& sp = sensor_plans[i];
    W_base[i] = ForceUp(data.X_base_body[sp.meas_body], ForceUp(sp.X_body_meas, value));
  }
  for (int i = 0; i < nsensors; ++i) {
    const BodyIndex k = sensor_plans[i].cut_body;
    G_base[i] = ForceUp(data.X_base_body[k], data.f[k]);
  }
}

bool Estimator::Impl::SensorsOk(const SubModelPlan& plan) const {
  bool ok = true;
  for (const auto& bound : plan.sensors) {
    ok = ok && health[bound.sensor] == SensorHealth::kOk;
  }
  return ok;
}

Vec6 Estimator::Impl::SubModelResidual(const SubModelPlan& plan) const {
  // H_s, the wrench the piece's motion and gravity need: its subtree's need minus that of the
  // subtrees beyond its lower sensors.
  Vec6 b = plan.above == kNone ? data.f[0] : G_base[plan.above];
  for (SensorIndex k : plan.below) {
    b -= G_base[k];
  }
  // Minus what the neighbours exert through the sensors.
  for (const auto& bound : plan.sensors) {
    b -= bound.sign * W_base[bound.sensor];
  }
  return b;
}

SubModelHealth Estimator::Impl::SolveContacts(const ContactSet& set, SubModelIndex s,
                                              const Vec6& residual) {
  const int first = set.first[s];
  if (set.SingleWrench(s)) {
    // Exact: F_c = (X_0c^*)^-1 F_e.
    const int ci = set.members[first];
    const Frame& fr = model->frames()[set.contacts[ci].frame];
    wrench[ci] = ForceDown(fr.X_body_frame, ForceDown(data.X_base_body[fr.body], residual));
    wrench_base[ci] = residual;
    return SubModelHealth::kOk;
  }
  const int k = solver.FillColumns(*model, data, set, s);
  if (solver.Factor() < k) {
    return SubModelHealth::kSingular;
  }
  const detail::VecK x = solver.qr.solve(residual);
  int at = 0;
  for (int i = 0; i < set.count[s]; ++i) {
    const int ci = set.members[first + i];
    const Contact& c = set.contacts[ci];
    const int u = detail::Unknowns(c.kind);
    wrench_base[ci].noalias() = solver.A.middleCols(at, u) * x.segment(at, u);
    wrench[ci] = detail::ContactWrench(c, x, at);
    at += u;
  }
  return SubModelHealth::kOk;
}

void Estimator::Impl::ProjectOnJoints(const ContactSet& set, EstimatorOutput* out) {
  out->external_joint_torques.setZero();
  std::fill(out->joint_valid.begin(), out->joint_valid.end(), true);
  // E and bad are all zero between samples (each entry is cleared once propagated).
  for (std::size_t c = 0; c < set.contacts.size(); ++c) {
    const Frame& fr = model->frames()[set.contacts[c].frame];
    if (!located_body.empty() && located_body[model->bodies()[fr.body].submodel] != kNone) {
      continue;  // localised: its force is projected from the located point (ProjectLocated)
    }
    E[fr.body] += wrench_base[c];
    if (!submodel_ok[model->bodies()[fr.body].submodel]) {
      bad[fr.body] = 1;
    }
  }
  for (const auto& pb : set.path) {
    const BodyIndex b = pb.body;
    if (pb.joint != kNone) {
      const JointIndex j = pb.joint;
      if (bad[b]) {
        out->joint_valid[j] = false;
      } else {
        // S_j . (E at b's origin in b's coordinates); the joint axis is b's +z (model.hpp).
        const Transform& X = data.X_base_body[b];
        const auto f = E[b].head<3>();
        out->external_joint_torques[j] =
            pb.prismatic ? X.R.col(2).dot(f) : X.R.col(2).dot(E[b].tail<3>() - X.p.cross(f));
      }
    }
    E[pb.parent] += E[b];
    bad[pb.parent] = static_cast<char>(bad[pb.parent] | bad[b]);
    E[b].setZero();
    bad[b] = 0;
  }
  E[0].setZero();
  bad[0] = 0;
}

void Estimator::Impl::JointTorques(EstimatorOutput* out) const {
  for (int j = 0; j < nq; ++j) {
    out->joint_torques[j] = out->joint_valid[j] ? tau_id[j] - out->external_joint_torques[j] : 0.0;
  }
}

bool Estimator::Impl::OutputShaped(const EstimatorOutput* out) const {
  if (out == nullptr || out->joint_torques.size() != nq ||
      out->external_joint_torques.size() != nq ||
      static_cast<int>(out->sensor_health.size()) != nsensors ||
      static_cast<int>(out->submodel_valid.size()) != nsub ||
      static_cast<int>(out->submodel_health.size()) != nsub ||
      static_cast<int>(out->joint_valid.size()) != nq || out->dq.size() != nq ||
      out->ddq.size() != nq || out->limbs.size() != limb_joints.size() ||
      out->located.size() != (locator ? locator->sub_models().size() : 0U)) {
    return false;
  }
  for (std::size_t l = 0; l < limb_joints.size(); ++l) {
    const LimbOutput& limb = out->limbs[l];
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
        ft_sizes_ok ? detail::PreprocessFt(options, in, i, true, &unused) : SensorHealth::kBadSize;
  }
  std::fill(out->submodel_valid.begin(), out->submodel_valid.end(), false);
  std::fill(out->submodel_health.begin(), out->submodel_health.end(), SubModelHealth::kRejected);
  std::fill(out->joint_valid.begin(), out->joint_valid.end(), false);
  for (LocatedContact& lc : out->located) {
    lc.status = LocationStatus::kNoForce;
  }
  FillLimbs(out);
}

// ---------------------------------------------------------------------------------------------
// Cycle: contact localisation (locator.hpp; docs/localisation.md)

void Estimator::Impl::LocateContact(const ContactSet& set, SubModelIndex s, const Vec6& residual,
                                    double t, bool solved, EstimatorOutput* out) {
  const int slot = locator->SlotOf(s);
  if (slot < 0) {
    return;
  }
  LocatedContact& lc = out->located[static_cast<std::size_t>(slot)];
  if (!solved) {
    lc.status = LocationStatus::kNoForce;
    return;
  }
  locator->Locate(slot, data, residual, t, &lc);
  const bool found = lc.status == LocationStatus::kLocated ||
                     lc.status == LocationStatus::kAmbiguous;
  if (found && set.count[s] == 1) {
    located_body[s] = lc.body;
    located_wrench_base[s] << lc.force_base, lc.point_base.cross(lc.force_base);
  }
}

void Estimator::Impl::ProjectLocated(EstimatorOutput* out) const {
  for (SubModelIndex s = 0; s < nsub; ++s) {
    if (located_body[s] == kNone) {
      continue;
    }
    const Vec3 f = located_wrench_base[s].head<3>();
    const Vec3 n = located_wrench_base[s].tail<3>();
    for (BodyIndex b = located_body[s]; b > 0; b = model->bodies()[b].parent) {
      const Body& body = model->bodies()[b];
      if (body.kind != BodyJointKind::kMoving) {
        continue;
      }
      const Transform& X = data.X_base_body[b];
      const bool prismatic = model->joints()[body.joint].type == JointType::kPrismatic;
      out->external_joint_torques[body.joint] +=
          prismatic ? X.R.col(2).dot(f) : X.R.col(2).dot(n - X.p.cross(f));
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
  m.health.assign(nsensors, SensorHealth::kOk);
  m.W_base.assign(nsensors, Vec6::Zero());
  m.G_base.assign(nsensors, Vec6::Zero());
  m.E.assign(m.nbodies, Vec6::Zero());
  m.bad.assign(m.nbodies, 0);
  m.submodel_ok.assign(m.nsub, 1);
  // Contact localisation: the locator over the shared surfaces (throws LocatorError, rethrown
  // as EstimatorError).
  if (options_.localisation.surfaces) {
    try {
      m.locator.emplace(model, options_.localisation);
    } catch (const LocatorError& e) {
      throw EstimatorError(where() + e.what());
    }
    m.located_body.assign(m.nsub, kNone);
    m.located_wrench_base.assign(m.nsub, Vec6::Zero());
  }
  m.ft_lowpass = detail::FtLowpass(options_, nsensors);
  m.derivatives = detail::DerivativeFilter(
      m.nq, detail::LowpassGain(options_.derivative_cutoff_hz, options_.sample_period),
      options_.sample_period);
  m.ReserveAll();

  // Contacts.
  std::vector<Contact> contacts = options_.contacts;
  if (contacts.empty()) {
    if (options_.default_contact_frames.empty()) {
      std::string msg = where() +
                        "no contacts: set contacts or default_contact_frames, one frame per "
                        "sub-model; the sub-models are:";
      for (SubModelIndex s = 0; s < m.nsub; ++s) {
        msg += "\n  " + detail::SubModelLabel(model, s);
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
        problems.push_back(where() + detail::SubModelLabel(model, s) + " has two contact frames, '" +
                           model.frames()[chosen[s]].name + "' and '" + name +
                           "'; give exactly one per sub-model");
        continue;
      }
      chosen[s] = *f;
      contacts.push_back(Contact{*f, ContactKind::kWrench, Vec3::UnitZ()});
    }
    for (SubModelIndex s = 0; s < m.nsub; ++s) {
      if (chosen[s] == kNone) {
        problems.push_back(where() + detail::SubModelLabel(model, s) +
                           " has no contact frame in default_contact_frames; name one of its "
                           "frames (e.g. '" +
                           model.bodies()[model.submodels()[s].bodies.back()].name + "')");
      }
    }
    ThrowIfAny(problems);
  }
  detail::PlanDiagnosis diag;
  if (detail::PlanContacts(model, m.ref_data, contacts, &m.active, &m.solver, &diag) !=
      Status::kOk) {
    throw EstimatorError(where() + detail::ExplainPlan(model, contacts, diag));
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
  const auto capacity = static_cast<std::size_t>(detail::kMaxUnknowns * m.nsub);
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
  if (m.locator) {
    out.located.resize(m.locator->sub_models().size());
    for (std::size_t i = 0; i < out.located.size(); ++i) {
      out.located[i].sub_model = m.locator->sub_models()[i];
    }
  }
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

Status Estimator::Impl::ReplaceContacts(std::span<const Contact> contacts,
                                        detail::PlanDiagnosis* diag) {
  const Status s = detail::PlanContacts(*model, ref_data, contacts, &scratch, &solver, diag);
  if (s == Status::kOk) {
    std::swap(active, scratch);
  }
  return s;
}

Status Estimator::SetContacts(std::span<const Contact> contacts) {
  return impl_->ReplaceContacts(contacts, nullptr);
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
  detail::PlanDiagnosis diag;
  if (impl_->ReplaceContacts(contacts, &diag) != Status::kOk) {
    throw EstimatorError("estimator contacts: " + detail::ExplainPlan(*model_, contacts, diag));
  }
}

std::string Estimator::CheckContacts(std::span<const Contact> contacts) const {
  // Plan into a set and a solver of its own so this stays const.
  const Impl& m = *impl_;
  ContactSet set;
  set.Reserve(m.nsub, m.nbodies);
  detail::ContactSolver solver;
  detail::PlanDiagnosis diag;
  if (detail::PlanContacts(*model_, m.ref_data, contacts, &set, &solver, &diag) == Status::kOk) {
    return "";
  }
  return "estimator contacts: " + detail::ExplainPlan(*model_, contacts, diag);
}

std::span<const Contact> Estimator::contacts() const { return impl_->active.contacts; }


void Estimator::ResetFilters() {
  Impl& m = *impl_;
  m.ft_lowpass.RestartAll();
  m.derivatives.Reset();
  if (m.locator) {
    m.locator->Reset();
  }
}

const ContactLocator* Estimator::locator() const {
  return impl_->locator ? &*impl_->locator : nullptr;
}

Status Estimator::Estimate(const EstimatorInput& in, EstimatorOutput* out) {
  Impl& m = *impl_;
  if (!m.OutputShaped(out)) {
    return Status::kBadSize;  // not made by MakeOutput: nothing written
  }
  out->t = in.t;
  const ContactSet* set = nullptr;
  if (const Status s = m.CheckSample(options_, in, out, &set); s != Status::kOk) {
    return s;
  }
  const bool estimate_derivatives = options_.derivatives == DerivativeSource::kEstimate;
  if (estimate_derivatives) {
    m.derivatives.Step(in.q);
  }
  const Eigen::Ref<const VecX> dq = estimate_derivatives ? m.derivatives.dq() : in.dq;
  const Eigen::Ref<const VecX> ddq = estimate_derivatives ? m.derivatives.ddq() : in.ddq;
  out->dq = dq;
  out->ddq = ddq;

  // Base motion, then the contact-free RNEA: every body's need (eq. 5) and tau_id.
  out->base = m.BaseFromImu(in.q, dq, ddq, in.imu);
  if (!Finite(out->base)) {
    m.Reject(in, out, true, options_);
    return Status::kNonFinite;
  }
  if (const Status s = Rnea(*model_, &m.data, in.q, dq, ddq, out->base, {}, m.tau_id);
      s != Status::kOk) {
    m.Reject(in, out, true, options_);
    return s;
  }
  m.PreprocessSensors(options_, in, out);

  // Per sub-model: residual (eq. 5-6), then its contacts (eq. 7-8); withheld when a bounding
  // sensor is unhealthy or the contact set is singular at this q.
  m.wrench.resize(set->contacts.size());
  m.wrench_base.resize(set->contacts.size());
  std::fill(m.located_body.begin(), m.located_body.end(), kNone);
  for (LocatedContact& lc : out->located) {
    lc.status = LocationStatus::kNoForce;
  }
  for (SubModelIndex s = 0; s < m.nsub; ++s) {
    const Impl::SubModelPlan& plan = m.plans[s];
    SubModelHealth health = SubModelHealth::kInvalidSensor;
    if (m.SensorsOk(plan)) {
      const Vec6 residual = m.SubModelResidual(plan);
      health = m.SolveContacts(*set, s, residual);
      if (m.locator) {
        m.LocateContact(*set, s, residual, in.t, health == SubModelHealth::kOk, out);
      }
    }
    const bool ok = health == SubModelHealth::kOk;
    if (!ok) {
      for (int i = 0; i < set->count[s]; ++i) {
        m.wrench[set->members[set->first[s] + i]].setZero();
        m.wrench_base[set->members[set->first[s] + i]].setZero();
      }
    }
    m.submodel_ok[s] = ok ? 1 : 0;
    out->submodel_valid[s] = ok;
    out->submodel_health[s] = health;
  }
  out->contacts.assign(set->contacts.begin(), set->contacts.end());
  out->contact_wrenches.assign(m.wrench.begin(), m.wrench.end());

  m.ProjectOnJoints(*set, out);  // eq. 9
  if (m.locator) {
    m.ProjectLocated(out);  // eq. 9 for the located forces
  }
  m.JointTorques(out);
  m.FillLimbs(out);
  return Status::kOk;
}

}  // namespace wbe::core
