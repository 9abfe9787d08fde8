#include "wbe/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/locator.hpp"
#include "wbe/core/mesh.hpp"

namespace wbe::sim {

using core::Status;

namespace {

/// A one-channel spec broadcast to n channels.
NoiseSpec Broadcast(const NoiseSpec& one, int n) {
  NoiseSpec s = NoiseSpec::Ideal(n);
  s.offset.setConstant(one.offset[0]);
  s.stddev.setConstant(one.stddev[0]);
  s.drift.setConstant(one.drift[0]);
  s.random_walk.setConstant(one.random_walk[0]);
  s.saturation.setConstant(one.saturation[0]);
  s.resolution.setConstant(one.resolution[0]);
  return s;
}

[[noreturn]] void FailName(const Named& named, const std::string& message) {
  throw ConfigError(named.where + ": " + message);
}

FrameIndex ResolveFrame(const core::Model& model, const Named& named) {
  const auto f = model.FindFrame(named.name);
  if (!f) {
    FailName(named, "model '" + model.robot_name() + "' has no frame (link) '" + named.name + "'");
  }
  return *f;
}

core::JointIndex ResolveJoint(const core::Model& model, const Named& named) {
  const auto j = model.FindJoint(named.name);
  if (!j) {
    FailName(named, "model '" + model.robot_name() + "' has no moving joint '" + named.name + "'");
  }
  return *j;
}

/// Splits a seed into independent streams.
std::uint64_t Stream(std::uint64_t seed, std::uint64_t index) {
  return seed * 0x100000001b3ULL + index * 0x9e3779b97f4a7c15ULL + 1;
}

}  // namespace

std::vector<DrawnPoke> DrawPokes(const core::Model& model, const Pokes& pokes, const VecX& q0) {
  std::vector<DrawnPoke> out;
  if (pokes.per_link == 0 || pokes.links.empty()) {
    return out;
  }
  core::LinkSurfaces surfaces;
  try {
    surfaces = core::LoadLinkSurfaces(model, model.source());
  } catch (const std::exception& e) {
    FailName(pokes.links[0], std::string("pokes need the links' collision surfaces: ") + e.what());
  }
  core::Data data(model);
  if (core::ForwardKinematics(model, &data, q0) != Status::kOk) {
    throw std::invalid_argument("sim: pokes: bad initial joint positions");
  }
  // Per poked link: its surface and the cumulative triangle areas (area-weighted draws).
  struct Target {
    FrameIndex frame = 0;
    const core::LinkSurface* surface = nullptr;
    std::vector<double> cumulative_area;
  };
  std::vector<Target> targets;
  for (const Named& named : pokes.links) {
    Target target;
    target.frame = ResolveFrame(model, named);
    const int i = surfaces.surface_of_frame[static_cast<std::size_t>(target.frame)];
    if (i < 0) {
      FailName(named, "link '" + named.name + "' has no collision geometry, so it cannot be poked");
    }
    target.surface = &surfaces.links[static_cast<std::size_t>(i)];
    double area = 0.0;
    const auto& v = target.surface->vertices;
    for (int k = 0; k < target.surface->triangles(); ++k) {
      const auto a = static_cast<std::size_t>(3 * k);
      area += 0.5 * (v[a + 1] - v[a]).cross(v[a + 2] - v[a]).norm();
      target.cumulative_area.push_back(area);
    }
    targets.push_back(std::move(target));
  }
  Rng rng(Stream(pokes.seed, 200));
  const double cos_cone = std::cos(pokes.cone_deg * M_PI / 180.0);
  const double period = 2.0 * pokes.ramp + pokes.hold + pokes.gap;
  const int total = pokes.per_link * static_cast<int>(targets.size());
  for (int k = 0; k < total; ++k) {
    const Target& target = targets[static_cast<std::size_t>(k) % targets.size()];
    const core::LinkSurface& surface = *target.surface;
    const Transform& X_body = data.X_base_body[static_cast<std::size_t>(surface.body)];
    bool found = false;
    for (int attempt = 0; attempt < 10000 && !found; ++attempt) {
      // A triangle by area, a point uniform on it.
      const double pick = rng.Uniform() * target.cumulative_area.back();
      const auto tri = static_cast<std::size_t>(
          std::lower_bound(target.cumulative_area.begin(), target.cumulative_area.end(), pick) -
          target.cumulative_area.begin());
      const Vec3 n = surface.normals[tri];
      if (n.isZero()) {
        continue;
      }
      const double r1 = std::sqrt(rng.Uniform());
      const double r2 = rng.Uniform();
      const Vec3 p = (1.0 - r1) * surface.vertices[3 * tri] +
                     r1 * (1.0 - r2) * surface.vertices[3 * tri + 1] +
                     r1 * r2 * surface.vertices[3 * tri + 2];
      // A direction within the cone about the inward normal (uniform on the spherical cap).
      const double c = 1.0 - rng.Uniform() * (1.0 - cos_cone);
      const double sn = std::sqrt(std::max(0.0, 1.0 - c * c));
      const double az = 2.0 * M_PI * rng.Uniform();
      const Vec3 a = n.unitOrthogonal();
      const Vec3 b = n.cross(a);
      const Vec3 dir = -(c * n + sn * (std::cos(az) * a + std::sin(az) * b));
      const double magnitude =
          pokes.force_min + rng.Uniform() * (pokes.force_max - pokes.force_min);
      // Reachable: behind the point, along the line, no surface of the robot for `reach`.
      const Vec3 p_base = X_body.Apply(p);
      const Vec3 d_base = X_body.R * dir;
      bool blocked = false;
      for (const core::LinkSurface& other : surfaces.links) {
        const Transform& X = data.X_base_body[static_cast<std::size_t>(other.body)];
        if (core::CrossesWithin(other, X.R.transpose() * (p_base - X.p), X.R.transpose() * d_base,
                                -pokes.reach, -1e-6)) {
          blocked = true;
          break;
        }
      }
      if (blocked) {
        continue;
      }
      const core::Frame& fr = model.frames()[static_cast<std::size_t>(target.frame)];
      const Mat3 R_link_body = fr.X_body_frame.R.transpose();
      DrawnPoke poke;
      poke.link = target.frame;
      poke.point = R_link_body * (p - fr.X_body_frame.p);
      poke.normal = R_link_body * n;
      poke.force = magnitude * (R_link_body * dir);
      poke.profile.frame = pokes.links[static_cast<std::size_t>(k) % targets.size()];
      poke.profile.point = poke.point;
      poke.profile.force = poke.force;
      poke.profile.world_axes = false;
      poke.profile.start = pokes.start + k * period;
      poke.profile.ramp = pokes.ramp;
      poke.profile.duration = pokes.hold;
      out.push_back(poke);
      found = true;
    }
    if (!found) {
      FailName(pokes.links[static_cast<std::size_t>(k) % targets.size()],
               "no reachable point found on link '" + surface.link + "' in 10000 draws");
    }
  }
  return out;
}

Transform StandingBasePose(const core::Model& model, const VecX& q, const Vec3& xy,
                           const Vec3& rpy) {
  core::Data data(model);
  if (core::ForwardKinematics(model, &data, q) != Status::kOk) {
    throw std::invalid_argument("sim: standing pose: bad joint positions");
  }
  const Transform R = Transform::FromXyzRpy(Vec3::Zero(), rpy);
  double lowest = 1e30;
  for (const char* sole : {"l_sole", "r_sole"}) {
    const auto f = model.FindFrame(sole);
    if (!f) {
      throw std::invalid_argument("sim: standing needs frames l_sole and r_sole; model '" +
                                  model.robot_name() + "' lacks '" + sole + "'");
    }
    lowest = std::min(lowest, (R * core::FramePose(model, data, *f)).p.z());
  }
  return Transform::FromXyzRpy(Vec3(xy.x(), xy.y(), -lowest), rpy);
}

Simulation::Simulation(const core::Model& model, const Scenario& scenario,
                       const ActuatorConfig* actuators)
    : model_(model), scenario_(scenario) {
  const int nq = model.nq();
  // --- initial pose ---
  q0_ = VecX::Zero(nq);
  for (const auto& [joint, value] : scenario.initial_pose) {
    q0_[ResolveJoint(model, joint)] = value;
  }
  // --- plant ---
  PlantOptions options;
  options.time_step = scenario.time_step;
  options.fixed_base = scenario.base == Scenario::BaseMode::kFixed;
  options.joint_limits = scenario.joint_limits;
  options.ground = scenario.ground;
  options.ground_friction = scenario.ground_friction;
  options.ground_stiffness = scenario.ground_stiffness;
  options.ground_damping = scenario.ground_damping;
  options.urdf_colliders = scenario.link_colliders;
  options.wall = scenario.wall;
  options.solver_iterations = scenario.solver_iterations;
  for (const auto& [frame, box] : scenario.boxes) {
    ResolveFrame(model, frame);
    options.boxes.push_back(box);
  }
  if (scenario.base == Scenario::BaseMode::kStanding) {
    options.X_world_base = StandingBasePose(model, q0_, scenario.base_position, scenario.base_rpy);
    if (scenario.boxes.empty() && !scenario.link_colliders) {
      // Without the mesh hulls: boxes fitted to the outline of the iCub sole meshes, bottom face on
      // the sole frame.
      for (const char* sole : {"l_sole", "r_sole"}) {
        BoxCollider box;
        box.frame = sole;
        box.size = Vec3(0.19, 0.08, 0.02);
        box.X_frame_box = Transform::FromXyzRpy(Vec3(0.03, 0.0, 0.01), Vec3::Zero());
        options.boxes.push_back(box);
      }
    }
  } else {
    options.X_world_base = Transform::FromXyzRpy(scenario.base_position, scenario.base_rpy);
  }
  plant_ = std::make_unique<Plant>(model, options);
  for (const std::string& warning : plant_->warnings()) {
    std::cerr << "sim: scenario '" << scenario.name << "': warning: " << warning << "\n";
  }
  plant_->SetState(q0_, VecX::Zero(nq), options.X_world_base);
  if (scenario.base == Scenario::BaseMode::kStanding) {
    // The soles' frames are on z = 0; the colliders' lowest point (the sole meshes reach
    // 10.5 mm below the iCub sole frames) is put on the ground instead.
    const double lowest = plant_->LowestColliderHeight();
    if (std::isfinite(lowest) && lowest != options.ground_height) {
      options.X_world_base.p.z() += options.ground_height - lowest;
      plant_->SetState(q0_, VecX::Zero(nq), options.X_world_base);
    }
  }

  // --- actuators and the torques that hold the initial pose ---
  preload_ = VecX::Zero(nq);
  if (scenario.base != Scenario::BaseMode::kFloating) {
    // Setup only: wbe's RNEA gives the static torques to preload the springs with (the plant's
    // truth never uses it). Standing: each sole carries half the weight.
    core::Data data(model);
    const VecX zero = VecX::Zero(nq);
    const Vec3 g_base = options.X_world_base.R.transpose() * options.gravity_world;
    std::vector<core::ExternalWrench> external;
    if (scenario.base == Scenario::BaseMode::kStanding) {
      core::Data fk(model);
      (void)core::ForwardKinematics(model, &fk, q0_);
      for (const char* sole : {"l_sole", "r_sole"}) {
        const FrameIndex f = *model.FindFrame(sole);
        const Mat3 R_world_sole = options.X_world_base.R * core::FramePose(model, fk, f).R;
        core::ExternalWrench w;
        w.frame = f;
        w.F_frame.head<3>() =
            R_world_sole.transpose() * Vec3(0.0, 0.0, 0.5 * model.total_mass() * 9.81);
        external.push_back(w);
      }
    }
    if (core::Rnea(model, &data, q0_, zero, zero, core::BaseMotion::Fixed(g_base), external,
                   preload_) != Status::kOk) {
      throw std::runtime_error("sim: cannot compute the holding torques of the initial pose");
    }
  }
  if (scenario.actuators_enabled) {
    if (actuators == nullptr) {
      throw std::invalid_argument("sim: scenario '" + scenario.name + "' needs actuators");
    }
    actuators_ = std::make_unique<Actuators>(model, *actuators);
    actuators_->Initialize(q0_, preload_);
    vartheta0_ = actuators_->transmission_position();
  }
  const int nm = actuators_ ? actuators_->nmotors() : 0;
  feedforward_ = VecX::Zero(nm);
  if (actuators_ && scenario.pd.enabled && scenario.pd.gravity_feedforward) {
    actuators_->JointTorqueToVoltage(preload_, feedforward_);
  }
  pd_mask_.assign(nq, scenario.pd.enabled && scenario.pd.joints.empty());
  for (const Named& joint : scenario.pd.joints) {
    pd_mask_[ResolveJoint(model, joint)] = true;
  }
  for (const JointProgram& entry : scenario.pd.setpoints) {
    const core::JointIndex j = ResolveJoint(model, entry.joint);
    if (!pd_mask_[j]) {
      FailName(entry.joint, "joint '" + entry.joint.name + "' is not under the PD (" +
                                (actuators_ ? "control.pd.joints" : "the scenario is passive") +
                                ")");
    }
    setpoint_joint_.push_back(j);
  }
  for (const ProgramEntry& entry : scenario.voltages) {
    const int k = actuators_ ? actuators_->FindMotor(entry.motor.name) : -1;
    if (k < 0) {
      std::string known;
      if (actuators_) {
        for (const auto& name : actuators_->motor_names()) {
          known += (known.empty() ? "" : ", ") + name;
        }
      }
      FailName(entry.motor,
               "no motor '" + entry.motor.name + "'" +
                   (actuators_ ? " (motors: " + known + ")" : " (scenario is passive)"));
    }
    program_motor_.push_back(k);
  }
  for (const Push& push : scenario.pushes) {
    push_frame_.push_back(ResolveFrame(model, push.frame));
  }
  pokes_ = DrawPokes(model, scenario.pokes, q0_);
  poke_period_ = 2.0 * scenario.pokes.ramp + scenario.pokes.hold + scenario.pokes.gap;
  // --- truth frames: one per sub-model at most ---
  truth_frame_of_submodel_.assign(model.submodels().size(), -1);
  auto add_truth_frame = [&](FrameIndex f, const Named* named) {
    const core::SubModelIndex s = model.SubModelOfFrame(f);
    if (truth_frame_of_submodel_[s] >= 0) {
      if (named != nullptr) {
        FailName(*named, "frames '" +
                             model.frames()[truth_frames_[truth_frame_of_submodel_[s]]].name +
                             "' and '" + named->name + "' are in the same sub-model '" +
                             model.submodels()[s].name + "'");
      }
      return;
    }
    truth_frame_of_submodel_[s] = static_cast<int>(truth_frames_.size());
    truth_frames_.push_back(f);
  };
  if (scenario.truth_frames.empty()) {
    for (const char* name : {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"}) {
      if (const auto f = model.FindFrame(name)) {
        add_truth_frame(*f, nullptr);
      }
    }
  } else {
    for (const Named& named : scenario.truth_frames) {
      add_truth_frame(ResolveFrame(model, named), &named);
    }
  }
  // --- sensors ---
  const SensorNoise& noise = scenario.sensors;
  if (!noise.imu_frame.name.empty()) {
    imu_frame_ = ResolveFrame(model, noise.imu_frame);
  } else if (const auto f = model.FindFrame("imu_frame")) {
    imu_frame_ = *f;
  } else {
    imu_frame_ = 0;
  }
  const auto& sensors = model.sensors();
  std::vector<NoiseSpec> ft_specs(sensors.size(), noise.ft);
  for (const auto& [named, spec] : noise.ft_per_sensor) {
    const auto s = model.FindSensor(named.name);
    if (!s) {
      FailName(named, "model '" + model.robot_name() + "' has no F/T sensor '" + named.name + "'");
    }
    ft_specs[*s] = spec;
  }
  const std::uint64_t seed = noise.seed;
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    ft_noise_.emplace_back(ft_specs[s], Stream(seed, 100 + s));
  }
  q_noise_ = NoisyChannel(Broadcast(noise.joint_position, nq), Stream(seed, 1));
  dq_noise_ = NoisyChannel(Broadcast(noise.joint_velocity, nq), Stream(seed, 2));
  ddq_noise_ = NoisyChannel(Broadcast(noise.joint_acceleration, nq), Stream(seed, 3));
  acc_noise_ = NoisyChannel(noise.accelerometer, Stream(seed, 4));
  gyro_noise_ = NoisyChannel(noise.gyroscope, Stream(seed, 5));
  base_acc_noise_ = NoisyChannel(noise.base_accelerometer, Stream(seed, 6));
  base_gyro_noise_ = NoisyChannel(noise.base_gyroscope, Stream(seed, 7));

  // --- buffers ---
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    body_frame_.push_back(*model.FindFrame(model.bodies()[b].name));
  }
  total_steps_ = static_cast<std::int64_t>(std::llround(scenario.duration / scenario.time_step));
  q_now_ = VecX::Zero(nq);
  dq_now_ = VecX::Zero(nq);
  q_next_ = VecX::Zero(nq);
  dq_next_ = VecX::Zero(nq);
  tau_ = VecX::Zero(nq);
  u_ = VecX::Zero(nm);
  pd_joint_ = VecX::Zero(nq);
  pd_target_ = vartheta0_.size() == nq ? vartheta0_ : VecX::Zero(nq);
  pd_motor_ = VecX::Zero(nm);
  external_u_ = VecX::Zero(nm);
  scratch3_ = VecX::Zero(3);
  scratch6_ = VecX::Zero(6);
  sample_.q = VecX::Zero(nq);
  sample_.dq = VecX::Zero(nq);
  sample_.ddq = VecX::Zero(nq);
  sample_.ft.assign(sensors.size(), Vec6::Zero());
  sample_.ft_offset.assign(sensors.size(), Vec6::Zero());
  sample_.motor_encoder = VecX::Zero(nm);
  sample_.external_wrench.assign(truth_frames_.size(), Vec6::Zero());
  sample_.push_wrench.assign(scenario.pushes.size(), Vec6::Zero());
  sample_.voltage = VecX::Zero(nm);
  sample_.current = VecX::Zero(nm);
  sample_.rotor_angle = VecX::Zero(nm);
  sample_.rotor_velocity = VecX::Zero(nm);
  sample_.spring_torque = VecX::Zero(nq);
  sample_.transmission_position = VecX::Zero(nq);
}

Simulation::~Simulation() = default;

Status Simulation::SetMotorVoltages(const Eigen::Ref<const VecX>& voltage) {
  if (!actuators_ || voltage.size() != external_u_.size()) {
    return Status::kBadSize;
  }
  if (!voltage.allFinite()) {
    return Status::kNonFinite;
  }
  external_u_ = voltage;
  return Status::kOk;
}

Status Simulation::Step() {
  Plant& plant = *plant_;
  const double t = plant.time();
  const double dt = plant.time_step();
  plant.JointState(q_now_, dq_now_);

  // --- actuators: spring torques on the links; voltages for the coming step ---
  if (actuators_) {
    actuators_->SpringTorques(q_now_, dq_now_, tau_);
    u_ = feedforward_;
    if (scenario_.pd.enabled) {
      // Collocated: on the motor-side (transmission) position, which a stiff loop through
      // the series spring needs to stay stable; the target is the initial transmission
      // position, so the preloaded pose is held, plus the setpoint programs.
      const VecX& vartheta = actuators_->transmission_position();
      const VecX& vartheta_dot = actuators_->transmission_velocity();
      for (std::size_t p = 0; p < setpoint_joint_.size(); ++p) {
        const core::JointIndex j = setpoint_joint_[p];
        pd_target_[j] = vartheta0_[j] + scenario_.pd.setpoints[p].program.Value(t);
      }
      for (int j = 0; j < model_.nq(); ++j) {
        pd_joint_[j] = pd_mask_[j] ? scenario_.pd.kp * (pd_target_[j] - vartheta[j]) -
                                         scenario_.pd.kd * vartheta_dot[j]
                                   : 0.0;
      }
      actuators_->JointToMotor(pd_joint_, pd_motor_);
      u_ += pd_motor_;
    }
    u_ += external_u_;
    for (std::size_t p = 0; p < program_motor_.size(); ++p) {
      u_[program_motor_[p]] += scenario_.voltages[p].program.Value(t);
    }
    sample_.current = actuators_->current();
    sample_.rotor_angle = actuators_->rotor_angle();
    sample_.rotor_velocity = actuators_->rotor_velocity();
    sample_.spring_torque = tau_;
    sample_.transmission_position = actuators_->transmission_position();
  } else {
    tau_.setZero();
  }
  Status status = plant.SetJointTorques(tau_);
  if (status != Status::kOk) {
    return status;
  }
  // --- pushes ---
  for (std::size_t p = 0; p < scenario_.pushes.size(); ++p) {
    const Push& push = scenario_.pushes[p];
    const double scale = push.Scale(t);
    if (scale == 0.0) {
      continue;
    }
    FrameWrench w;
    w.frame = push_frame_[p];
    w.point = push.point;
    w.force = scale * push.force;
    w.moment = scale * push.moment;
    w.world_axes = push.world_axes;
    status = plant.AddExternalWrench(w);
    if (status != Status::kOk) {
      return status;
    }
  }
  // --- pokes: at most one at a time ---
  sample_.poke = -1;
  sample_.poke_force.setZero();
  if (!pokes_.empty() && t >= scenario_.pokes.start) {
    const auto k = static_cast<std::size_t>((t - scenario_.pokes.start) / poke_period_);
    if (k < pokes_.size()) {
      const DrawnPoke& poke = pokes_[k];
      const double scale = poke.profile.Scale(t);
      if (scale > 0.0) {
        FrameWrench w;
        w.frame = poke.link;
        w.point = poke.point;
        w.force = scale * poke.force;
        w.world_axes = false;
        status = plant.AddExternalWrench(w);
        if (status != Status::kOk) {
          return status;
        }
        sample_.poke = static_cast<int>(k);
        sample_.poke_force = w.force;
      }
    }
  }
  status = plant.Step();
  if (status != Status::kOk) {
    return status;
  }
  if (actuators_) {
    plant.JointState(q_next_, dq_next_);
    status = actuators_->Advance(dt, q_now_, dq_now_, q_next_, dq_next_, u_);
    if (status != Status::kOk) {
      return status;
    }
    sample_.voltage = actuators_->voltage();  // as applied over the step (after saturation)
  }

  // --- sample at t ---
  const PlantTruth& truth = plant.truth();
  sample_.t = t;
  sample_.step = step_;
  q_noise_.Apply(t, dt, truth.q, sample_.q);
  dq_noise_.Apply(t, dt, truth.dq, sample_.dq);
  ddq_noise_.Apply(t, dt, truth.ddq, sample_.ddq);
  base_acc_noise_.Apply(t, dt, truth.base_proper_acceleration, scratch3_);
  sample_.base_proper_acceleration = scratch3_;
  base_gyro_noise_.Apply(t, dt, truth.base_angular_velocity, scratch3_);
  sample_.base_angular_velocity = scratch3_;
  sample_.base_angular_acceleration = truth.base_angular_acceleration;
  for (std::size_t s = 0; s < ft_noise_.size(); ++s) {
    ft_noise_[s].Apply(t, dt, truth.ft[s], scratch6_);
    sample_.ft[s] = scratch6_;
    sample_.ft_offset[s] = ft_noise_[s].bias();
  }
  const Vec6 imu_acc = plant.FrameProperAcceleration(imu_frame_);
  const Vec6 imu_vel = plant.FrameVelocity(imu_frame_);
  acc_noise_.Apply(t, dt, imu_acc.head<3>(), scratch3_);
  sample_.imu_proper_acceleration = scratch3_;
  gyro_noise_.Apply(t, dt, imu_vel.tail<3>(), scratch3_);
  sample_.imu_angular_velocity = scratch3_;
  if (actuators_) {
    const double counts = scenario_.sensors.motor_encoder_counts;
    const double step_rad = counts > 0.0 ? 2.0 * M_PI / counts : 0.0;
    for (int k = 0; k < actuators_->nmotors(); ++k) {
      sample_.motor_encoder[k] = Quantise(sample_.rotor_angle[k], step_rad);
    }
  }
  // Truth: external wrenches per truth frame, pushes at their frames.
  for (auto& w : sample_.external_wrench) {
    w.setZero();
  }
  for (BodyIndex b = 0; b < model_.nbodies(); ++b) {
    const int k = truth_frame_of_submodel_[model_.bodies()[b].submodel];
    if (k < 0) {
      continue;
    }
    const Vec6 W = truth.contact_wrench[b] + truth.applied_wrench[b];
    if (W.isZero(0.0)) {
      continue;
    }
    const Transform X_frame_body =
        plant.FramePoseWorld(truth_frames_[k]).Inverse() * plant.FramePoseWorld(body_frame_[b]);
    sample_.external_wrench[k] += X_frame_body.ForceToParent(W);
  }
  if (plant.options().fixed_base) {
    // The mount holds a fixed base: an external wrench on the base's sub-model.
    const int k = truth_frame_of_submodel_[model_.bodies()[0].submodel];
    if (k >= 0) {
      const Transform X_frame_base =
          plant.FramePoseWorld(truth_frames_[k]).Inverse() * plant.FramePoseWorld(0);
      sample_.external_wrench[k] += X_frame_base.ForceToParent(truth.base_wrench);
    }
  }
  for (std::size_t p = 0; p < scenario_.pushes.size(); ++p) {
    const Push& push = scenario_.pushes[p];
    const double scale = push.Scale(t);
    const Mat3 R = plant.FramePoseWorld(push_frame_[p]).R;
    const Vec3 f = scale * (push.world_axes ? Vec3(R.transpose() * push.force) : push.force);
    const Vec3 m = scale * (push.world_axes ? Vec3(R.transpose() * push.moment) : push.moment);
    sample_.push_wrench[p].head<3>() = f;
    sample_.push_wrench[p].tail<3>() = m + push.point.cross(f);
  }
  ++step_;
  return Status::kOk;
}

}  // namespace wbe::sim
