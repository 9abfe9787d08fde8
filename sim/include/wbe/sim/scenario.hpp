#pragma once
/// Scenario files (config/scenarios/*.yaml; every key in docs/sim.md). Loading is strict:
/// an unknown key, a wrong type or a duplicate key is a ConfigError that names the file, the
/// line and the key. Names (joints, motors, frames, sensors) are checked against the model when
/// the Simulation is built, with the same file:line in the message.

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "wbe/sim/config_error.hpp"
#include "wbe/sim/plant.hpp"
#include "wbe/sim/sensors.hpp"

namespace wbe::sim {

/// A name from a file, with where it was written (for errors found against the model).
struct Named {
  std::string name;
  std::string where;  ///< "file:line:col: key.path"
};

/// A time profile u(t) (voltage [V] for motor programs).
struct Program {
  enum class Type { kConstant, kStep, kSine, kChirp };
  Type type = Type::kConstant;
  double amplitude = 0.0;
  double offset = 0.0;
  double frequency = 1.0;      ///< [Hz] sine; chirp start frequency
  double frequency_end = 1.0;  ///< [Hz] chirp end frequency (linear sweep)
  double phase = 0.0;          ///< [rad]
  double start = 0.0;          ///< [s] zero before
  double duration = 1e30;      ///< [s] zero after start + duration
  /// Cycle: the value at time t.
  [[nodiscard]] double Value(double t) const;
};

/// A scripted push: a force (and moment) at a point of a frame, with a trapezoidal profile.
struct Push {
  Named frame;
  core::Vec3 point = core::Vec3::Zero();   ///< in the frame [m]
  core::Vec3 force = core::Vec3::Zero();   ///< [N]
  core::Vec3 moment = core::Vec3::Zero();  ///< [N m]
  bool world_axes = false;                 ///< force/moment given in world axes (else the frame's)
  double start = 0.0;                      ///< [s]
  double duration = 0.0;                   ///< [s] at full force, after the ramp up
  double ramp = 0.0;                       ///< [s] linear ramp up before and down after
  /// [s] > 0: the push repeats every period from `start` (at least duration + 2 ramp); 0: once.
  double period = 0.0;
  int count = 1;  ///< pushes in all (with a period; default: unlimited)
  /// Cycle: the profile scale in [0, 1] at time t.
  [[nodiscard]] double Scale(double t) const;
};

/// Random pokes (the localisation suite, docs/localisation.md): `per_link` points drawn on each
/// link's collision surface (seeded), each a pure force of force_min..force_max within
/// cone_deg of the inward normal, fixed in the link; applied one at a time, round robin over
/// the links (poke k on links[k % n]), each ramp / hold / ramp, then a gap with nothing.
struct Pokes {
  std::vector<Named> links;
  int per_link = 0;  ///< 0: no pokes
  std::uint64_t seed = 1;
  double force_min = 5.0;   ///< [N]
  double force_max = 20.0;  ///< [N]
  double cone_deg = 30.0;   ///< largest angle between the force and the inward normal [deg]
  double start = 0.5;       ///< [s] the first poke's start
  double ramp = 0.05;       ///< [s]
  double hold = 0.25;       ///< [s] at full force
  double gap = 0.15;        ///< [s] between the end of one poke and the next
  /// [m] a poke's point must be reachable: its line, behind the point over this length, crosses
  /// no surface of the robot (at the initial pose), so a finger can push there.
  double reach = 0.05;
};

struct ProgramEntry {
  Named motor;
  Program program;
};

/// A program on a joint: the PD's setpoint offset [rad] (control.pd.setpoints).
struct JointProgram {
  Named joint;
  Program program;
};

struct PdControl {
  bool enabled = false;
  std::vector<Named> joints;  ///< empty = every joint
  /// Gains on the motor-side (transmission) joint position vartheta, the collocated loop, in
  /// joint space and mapped to motor voltages by T^-T (eq. 10).
  double kp = 0.0;  ///< [V/rad]
  double kd = 0.0;  ///< [V s/rad]
  /// Adds the voltage that holds the initial pose against gravity at stall.
  bool gravity_feedforward = true;
  /// Programs added to the target (the initial motor-side position) of these joints [rad]:
  /// the joint is moved through a trajectory instead of held.
  std::vector<JointProgram> setpoints;
};

struct SensorNoise {
  std::uint64_t seed = 1;
  NoiseSpec ft = NoiseSpec::Ideal(6);
  std::vector<std::pair<Named, NoiseSpec>> ft_per_sensor;
  NoiseSpec joint_position = NoiseSpec::Ideal(1);  ///< joint-side encoder
  NoiseSpec joint_velocity = NoiseSpec::Ideal(1);
  NoiseSpec joint_acceleration = NoiseSpec::Ideal(1);
  double motor_encoder_counts = 0.0;  ///< per rotor revolution; 0 = not quantised
  Named imu_frame;  ///< empty = "imu_frame" if the model has it, else the base link
  NoiseSpec accelerometer = NoiseSpec::Ideal(3);
  NoiseSpec gyroscope = NoiseSpec::Ideal(3);
  NoiseSpec base_accelerometer = NoiseSpec::Ideal(3);  ///< the replay "base" record
  NoiseSpec base_gyroscope = NoiseSpec::Ideal(3);
};

struct Scenario {
  std::string name;
  std::string source;        ///< the file
  std::string model;         ///< robot name or URDF path ("" = iCubGenova04); --model overrides
  double duration = 1.0;     ///< [s]
  double time_step = 0.001;  ///< [s]
  int log_every = 1;         ///< log one sample every this many steps

  enum class BaseMode { kFixed, kStanding, kFloating };
  BaseMode base = BaseMode::kFixed;
  core::Vec3 base_position = core::Vec3(0.0, 0.0, 0.6);  ///< [m]; standing: x, y only
  core::Vec3 base_rpy = core::Vec3::Zero();
  std::vector<std::pair<Named, double>> initial_pose;  ///< joint -> [rad]

  std::filesystem::path actuators;  ///< resolved; empty = config/actuators.yaml of the source
  bool actuators_enabled = true;    ///< false: no motors, joint torques zero (passive robot)
  bool joint_limits = true;

  PdControl pd;
  std::vector<ProgramEntry> voltages;
  std::vector<Push> pushes;
  Pokes pokes;

  bool ground = false;  ///< on by default for standing
  double ground_friction = 1.0;
  double ground_stiffness = 0.0;  ///< [N/m] of the whole robot-ground contact; 0 = rigid
  double ground_damping = 0.0;    ///< [N s/m]
  /// Colliders from the URDF (convex hulls of the STL meshes; PlantOptions::urdf_colliders).
  bool link_colliders = true;
  /// Extra boxes; without link colliders, standing defaults to boxes under both soles.
  std::vector<std::pair<Named, BoxCollider>> boxes;
  std::optional<CompliantWall> wall;
  int solver_iterations = 30;

  SensorNoise sensors;
  /// Frames at which truth reports the total external wrench per sub-model (at most one per
  /// sub-model); empty = root_link, l_hand, r_hand, l_sole, r_sole where present.
  std::vector<Named> truth_frames;
};

/// Setup: reads and validates a scenario file (syntax, keys, types, ranges).
Scenario LoadScenario(const std::filesystem::path& file);
Scenario ParseScenario(const std::string& yaml, const std::string& source_name,
                       const std::filesystem::path& relative_to = {});

}  // namespace wbe::sim
