#pragma once
/// A scenario run: the Bullet plant, the actuators beside it, the controllers (voltage programs
/// and a joint PD in voltage), scripted pushes and the sensor models (see docs/sim.md).
///
/// One Step() advances the plant by one time step t_n -> t_n+1; afterwards sample() describes
/// t_n: what the sensors read (the replay input) and the truth. Setup (constructor) may throw
/// ConfigError naming the scenario file, line and key of an unknown joint/motor/frame; Step is
/// cycle (no throw; no allocation once contacts are established).

#include <memory>
#include <string>
#include <vector>

#include "wbe/sim/actuators.hpp"
#include "wbe/sim/plant.hpp"
#include "wbe/sim/scenario.hpp"
#include "wbe/sim/sensors.hpp"

namespace wbe::sim {

/// One drawn poke (Scenario::pokes): a pure force at a point of a link's collision surface.
struct DrawnPoke {
  FrameIndex link = 0;
  Vec3 point = Vec3::Zero();   ///< on the surface, link frame [m]
  Vec3 normal = Vec3::Zero();  ///< the surface's outward unit normal there, link frame
  Vec3 force = Vec3::Zero();   ///< at full force, link frame [N]
  Push profile;                ///< start, ramp and hold (frame, point and force as above)
};

/// Setup: draws the pokes of `pokes` on the collision surfaces of the model's URDF (the
/// core's STL reader, as the plant's colliders), with the robot at joint positions q0 for the
/// reachability test. Throws ConfigError naming the scenario key of a link that is not in the
/// model or has no collision geometry, or of a link where no reachable point was found.
std::vector<DrawnPoke> DrawPokes(const core::Model& model, const Pokes& pokes, const VecX& q0);

/// One sample at time t (all vectors sized once).
struct SimSample {
  double t = 0.0;
  std::int64_t step = 0;
  // --- measured: the replay input ---
  VecX q, dq, ddq;  ///< joint encoders (quantised/noisy per the scenario), model joint order
  Vec3 base_proper_acceleration = Vec3::Zero();  ///< base link frame coordinates
  Vec3 base_angular_velocity = Vec3::Zero();
  Vec3 base_angular_acceleration = Vec3::Zero();
  std::vector<Vec6> ft;  ///< model.sensors() order, URDF frame and direction
  // --- other measurements ---
  Vec3 imu_proper_acceleration = Vec3::Zero();  ///< at the IMU frame, its coordinates
  Vec3 imu_angular_velocity = Vec3::Zero();
  VecX motor_encoder;  ///< rotor angles [rad], quantised to the encoder counts
  // --- truth ---
  /// Per truth frame: the total external wrench (contacts, pushes and, for a fixed base, the
  /// mount; no gravity) on that frame's sub-model, about the frame's origin, in its coordinates.
  std::vector<Vec6> external_wrench;
  /// Per scenario push: its wrench at the push frame's origin, in the frame's coordinates.
  std::vector<Vec6> push_wrench;
  /// Per F/T sensor (model.sensors() order): the sensor model's offset at t, constant + drift t
  /// + random walk, without the white noise: ft - truth ft - noise, what a perfect offset
  /// tracker would subtract (URDF frame and direction).
  std::vector<Vec6> ft_offset;
  /// The poke applied over this step (index into Simulation::pokes()), or -1: none.
  int poke = -1;
  Vec3 poke_force = Vec3::Zero();  ///< its force now (profile applied), link frame [N]
  // --- actuator state at t ---
  VecX voltage, current, rotor_angle, rotor_velocity;  ///< per motor
  VecX spring_torque, transmission_position;           ///< per joint
};

class Simulation {
 public:
  /// Setup: builds the plant and actuators from a scenario. `actuators` is used unless the
  /// scenario is passive.
  Simulation(const core::Model& model, const Scenario& scenario, const ActuatorConfig* actuators);
  ~Simulation();

  /// Cycle: one plant step; then sample() describes the step's start.
  core::Status Step();
  /// Cycle: extra motor voltages [V] (per motor, actuators()->motor_names() order) added to the
  /// scenario's programs and PD from the next Step on, held until changed: the input of an
  /// external controller (wbe experiment). kBadSize on a wrong size or a passive scenario,
  /// kNonFinite on NaN/inf (the previous command stays).
  core::Status SetMotorVoltages(const Eigen::Ref<const VecX>& voltage);
  [[nodiscard]] bool done() const { return step_ >= total_steps_; }
  [[nodiscard]] std::int64_t total_steps() const { return total_steps_; }
  [[nodiscard]] const SimSample& sample() const { return sample_; }
  [[nodiscard]] const PlantTruth& truth() const { return plant_->truth(); }
  [[nodiscard]] const Plant& plant() const { return *plant_; }
  [[nodiscard]] const Actuators* actuators() const { return actuators_.get(); }
  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  /// The scenario's pokes, drawn at setup (empty without `pokes`).
  [[nodiscard]] const std::vector<DrawnPoke>& pokes() const { return pokes_; }
  [[nodiscard]] const core::Model& model() const { return model_; }
  /// The frames of sample().external_wrench.
  [[nodiscard]] const std::vector<FrameIndex>& truth_frames() const { return truth_frames_; }
  [[nodiscard]] FrameIndex imu_frame() const { return imu_frame_; }
  /// The joint torques that held the initial pose (actuator preload) [N m].
  [[nodiscard]] const VecX& preload() const { return preload_; }

 private:
  const core::Model& model_;
  Scenario scenario_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<Actuators> actuators_;
  std::int64_t step_ = 0;
  std::int64_t total_steps_ = 0;
  VecX q0_, vartheta0_, preload_, feedforward_, q_now_, dq_now_, q_next_, dq_next_, tau_, u_,
      pd_joint_, pd_target_, pd_motor_, external_u_;
  std::vector<bool> pd_mask_;
  std::vector<int> program_motor_;
  std::vector<core::JointIndex> setpoint_joint_;  ///< per scenario.pd.setpoints entry
  std::vector<FrameIndex> push_frame_;
  std::vector<DrawnPoke> pokes_;
  double poke_period_ = 0.0;
  std::vector<FrameIndex> truth_frames_;
  std::vector<FrameIndex> body_frame_;
  std::vector<int> truth_frame_of_submodel_;
  FrameIndex imu_frame_ = 0;
  std::vector<NoisyChannel> ft_noise_;
  NoisyChannel q_noise_, dq_noise_, ddq_noise_, acc_noise_, gyro_noise_, base_acc_noise_,
      base_gyro_noise_;
  VecX scratch3_, scratch6_;
  SimSample sample_;
};

/// Setup: the base pose that puts the lowest sole (frames l_sole, r_sole) on the plane z = 0 at
/// joint positions q, with the base rotated by rpy and at (x, y).
Transform StandingBasePose(const core::Model& model, const VecX& q, const Vec3& xy,
                           const Vec3& rpy);

}  // namespace wbe::sim
