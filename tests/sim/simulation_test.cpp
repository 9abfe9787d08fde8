// Scenarios and whole runs: shipped files, strict errors, determinism, pushes and contact truth,
// the IMU, sensor noise, and the elbow's resonance from the chirp.

#include "wbe/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "sim_test_util.hpp"
#include "wbe/core/dynamics.hpp"
#include "wbe/core/locator.hpp"

namespace wbe::sim {
namespace {

using test::Icub;
using test::Near;

std::filesystem::path ScenarioPath(const std::string& name) {
  return test::SourcePath("config/scenarios/" + name + ".yaml");
}

std::filesystem::path Fixture(const std::string& name) {
  return std::filesystem::path(WBE_SIM_FIXTURES) / name;
}

const ActuatorConfig& Shipped() {
  static const ActuatorConfig config =
      LoadActuatorConfig(test::SourcePath("config/actuators.yaml"), Icub());
  return config;
}

std::string ScenarioError(const std::string& yaml) {
  try {
    const Scenario s = ParseScenario(yaml, "s.yaml", test::SourcePath("config/scenarios"));
    Simulation simulation(Icub(), s, &Shipped());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scenario, ShippedScenariosLoadAndBuild) {
  for (const char* name : {"static_pose", "push_left_hand", "standing", "elbow_chirp"}) {
    const Scenario s = LoadScenario(ScenarioPath(name));
    EXPECT_EQ(s.name, name);
    EXPECT_TRUE(std::filesystem::exists(s.actuators)) << s.actuators;
    Simulation simulation(Icub(), s, &Shipped());
    EXPECT_GT(simulation.total_steps(), 0);
  }
  const Scenario push = LoadScenario(ScenarioPath("push_left_hand"));
  ASSERT_EQ(push.pushes.size(), 1U);
  EXPECT_EQ(push.pushes[0].frame.name, "l_hand");
  EXPECT_DOUBLE_EQ(push.pushes[0].force.norm(), 5.0);
  EXPECT_DOUBLE_EQ(push.pushes[0].duration, 2.0);
  EXPECT_EQ(LoadScenario(ScenarioPath("standing")).base, Scenario::BaseMode::kStanding);
}

TEST(Scenario, BadFilesNameTheKeyAndLine) {
  EXPECT_EQ(ScenarioError("duration: 1\nbase: {mode: fixed}\ninitail_pose: {l_elbow: 1}\n"),
            "s.yaml:3:1: initail_pose: unknown key 'initail_pose' (allowed: name, "
            "description, model, duration, time_step, log_every, base, initial_pose, actuators, "
            "passive, joint_limits, control, pushes, pokes, contacts, solver_iterations, sensors, "
            "truth_frames)");
  EXPECT_EQ(ScenarioError("duration: 1\ninitial_pose:\n  l_elbw: 0.5\n"),
            "s.yaml:3:11: initial_pose.l_elbw: model 'iCub' has no moving joint 'l_elbw'");
  EXPECT_EQ(ScenarioError("duration: 1\nbase: {mode: flying}\n"),
            "s.yaml:2:14: base.mode: unknown base mode 'flying' (expected fixed, standing "
            "or floating)");
  EXPECT_EQ(ScenarioError("duration: fast\n"),
            "s.yaml:1:11: duration: expected a number, got 'fast'");
  EXPECT_NE(ScenarioError("base: {mode: fixed}\n").find("needs a duration"), std::string::npos);
  // The one YAML dialect (docs/config.md): a quoted number is a string, an empty string an error.
  EXPECT_EQ(ScenarioError("duration: '1'\n"),
            "s.yaml:1:11: duration: expected a number, got the quoted string '1'");
  EXPECT_EQ(ScenarioError("duration: 1\nname: ''\n"),
            "s.yaml:2:7: name: expected a non-empty string");
  EXPECT_NE(ScenarioError("duration: 1\nduration: 2\n").find("duplicate key 'duration'"),
            std::string::npos);
  const std::string motor = ScenarioError(
      "duration: 1\ncontrol:\n  voltages:\n    l_shoulder_pitch: {type: sine, amplitude: 1}\n");
  EXPECT_NE(motor.find("s.yaml:4:23: control.voltages.l_shoulder_pitch: no motor"),
            std::string::npos)
      << motor;
  EXPECT_NE(motor.find("l_shoulder_m1"), std::string::npos) << "lists the motors";
  const std::string frame =
      ScenarioError("duration: 1\npushes:\n  - {frame: l_hnd, force: [1, 0, 0]}\n");
  EXPECT_NE(
      frame.find("s.yaml:3:13: pushes[0].frame: model 'iCub' has no frame (link) 'l_hnd'"),
      std::string::npos)
      << frame;
  EXPECT_NE(ScenarioError("duration: 1\nsensors: {ft: {stddev: [1, 2]}}\n")
                .find("sensors.ft.stddev: expected a list of 6 numbers, got 2"),
            std::string::npos);
  EXPECT_NE(
      ScenarioError("duration: 1\ntruth_frames: [l_hand, l_forearm]\n").find("same sub-model"),
      std::string::npos);
  const std::string stiffness = ScenarioError("duration: 1\ncontacts:\n  ground_stiffness: -5.0\n");
  EXPECT_NE(stiffness.find("s.yaml:3:21: contacts.ground_stiffness: expected a number >= 0"), std::string::npos)
      << stiffness;
  const std::string colliders = ScenarioError("duration: 1\ncontacts: {link_colliders: maybe}\n");
  EXPECT_NE(colliders.find("contacts.link_colliders: expected true or false"), std::string::npos) << colliders;
  const std::string key = ScenarioError("duration: 1\ncontacts: {ground_stifness: 1}\n");
  EXPECT_NE(key.find("unknown key 'ground_stifness'"), std::string::npos) << key;
  // And from a file, with the file's name.
  try {
    (void)LoadScenario(Fixture("bad_key.yaml"));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_key.yaml:5:1: initail_pose: unknown key"), std::string::npos)
        << e.what();
  }
}

TEST(Scenario, ProgramsAndPushProfiles) {
  Program chirp;
  chirp.type = Program::Type::kChirp;
  chirp.amplitude = 2.0;
  chirp.frequency = 1.0;
  chirp.frequency_end = 13.0;
  chirp.start = 0.5;
  chirp.duration = 12.0;
  EXPECT_EQ(chirp.Value(0.4), 0.0);
  EXPECT_EQ(chirp.Value(12.6), 0.0);
  // Instantaneous frequency f0 + (f1 - f0) s / T: zero crossings get closer.
  EXPECT_NEAR(chirp.Value(0.5 + 0.25), 2.0 * std::sin(2 * M_PI * (0.25 + 0.5 * 1.0 * 0.0625)),
              1e-12);
  Push push;
  push.start = 1.0;
  push.ramp = 0.1;
  push.duration = 2.0;
  EXPECT_EQ(push.Scale(0.99), 0.0);
  EXPECT_NEAR(push.Scale(1.05), 0.5, 1e-12);
  EXPECT_EQ(push.Scale(2.0), 1.0);
  EXPECT_NEAR(push.Scale(3.15), 0.5, 1e-12);
  EXPECT_EQ(push.Scale(3.3), 0.0);
}

TEST(Scenario, PeriodicPushesRepeatAndMustNotOverlap) {
  // Every 15 s from 3 s: 2 s at full force with 0.1 s ramps, four times.
  const Scenario s = ParseScenario(
      "duration: 1\npushes:\n  - {frame: l_hand, force: [0, 0, -5], start: 3.0, ramp: 0.1, "
      "duration: 2.0, period: 15.0, count: 4}\n",
      "s.yaml");
  ASSERT_EQ(s.pushes.size(), 1U);
  const Push& push = s.pushes[0];
  EXPECT_EQ(push.count, 4);
  for (int n = 0; n < 4; ++n) {
    const double t0 = 3.0 + 15.0 * n;
    EXPECT_EQ(push.Scale(t0 - 0.01), 0.0) << n;
    EXPECT_NEAR(push.Scale(t0 + 0.05), 0.5, 1e-9) << n;
    EXPECT_EQ(push.Scale(t0 + 1.0), 1.0) << n;
    EXPECT_NEAR(push.Scale(t0 + 2.15), 0.5, 1e-9) << n;
    EXPECT_EQ(push.Scale(t0 + 2.3), 0.0) << n;
  }
  EXPECT_EQ(push.Scale(3.0 + 15.0 * 4 + 1.0), 0.0) << "a fifth push: count is 4";
  // Without a count, a period repeats for the whole run.
  const Scenario forever = ParseScenario(
      "duration: 1\npushes:\n  - {frame: l_hand, force: [1, 0, 0], duration: 1.0, period: 2.0}\n",
      "s.yaml");
  EXPECT_EQ(forever.pushes[0].Scale(1000.5), 1.0);
  EXPECT_EQ(forever.pushes[0].Scale(1001.5), 0.0);
  // Overlapping repeats and a count without a period are errors naming the key.
  EXPECT_EQ(ScenarioError("duration: 1\npushes:\n  - {frame: l_hand, force: [1, 0, 0], "
                          "duration: 2.0, ramp: 0.5, period: 2.5}\n"),
            "s.yaml:3:73: pushes[0].period: shorter than one push (duration + 2 ramp = 3 s): "
            "the repeats would overlap");
  EXPECT_NE(ScenarioError("duration: 1\npushes:\n  - {frame: l_hand, force: [1, 0, 0], "
                          "duration: 2.0, count: 3}\n")
                .find("pushes[0].count: a push repeated more than once needs a period"),
            std::string::npos);
}

TEST(Simulation, PdSetpointProgramsMoveTheJoints) {
  // A 0.4 rad, 0.5 Hz sine on the left elbow's PD target: the joint follows it (the PD acts
  // on the motor side, through the series spring, so with lag and some error), the other
  // joints stay where they were; an unknown joint or one outside the PD is an error.
  Scenario s = ParseScenario(
      "duration: 2.0\nbase: {mode: fixed, position: [0, 0, 0.6]}\n"
      "initial_pose: {l_elbow: 0.9, r_elbow: 0.9}\n"
      "control:\n  pd:\n    kp: 40.0\n    kd: 0.5\n"
      "    setpoints:\n      l_elbow: {type: sine, amplitude: 0.4, frequency: 0.5}\n",
      "s.yaml", test::SourcePath("config/scenarios"));
  ASSERT_EQ(s.pd.setpoints.size(), 1U);
  Simulation simulation(Icub(), s, &Shipped());
  const core::JointIndex elbow = Icub().JointIndexOf("l_elbow");
  const core::JointIndex right = Icub().JointIndexOf("r_elbow");
  double lo = 1e9, hi = -1e9, worst = 0.0, right_moved = 0.0;
  while (!simulation.done()) {
    ASSERT_EQ(simulation.Step(), core::Status::kOk);
    const double t = simulation.sample().t;
    const double q = simulation.truth().q[elbow];
    lo = std::min(lo, q);
    hi = std::max(hi, q);
    worst = std::max(worst, std::abs(q - (0.9 + 0.4 * std::sin(M_PI * t))));
    right_moved = std::max(right_moved, std::abs(simulation.truth().q[right] - 0.9));
  }
  EXPECT_GT(hi - lo, 0.6) << "the elbow swings through most of the 0.8 rad of the program";
  EXPECT_LT(worst, 0.15) << "and follows it";
  EXPECT_LT(right_moved, 0.02) << "the other elbow is held";
  EXPECT_NE(ScenarioError("duration: 1\ncontrol:\n  pd:\n    kp: 1\n    setpoints:\n"
                          "      l_elbw: {type: sine, amplitude: 0.1}\n")
                .find("s.yaml:6:15: control.pd.setpoints.l_elbw: model 'iCub' has no moving "
                      "joint 'l_elbw'"),
            std::string::npos);
  EXPECT_NE(ScenarioError("duration: 1\ncontrol:\n  pd:\n    kp: 1\n    joints: [r_elbow]\n"
                          "    setpoints:\n      l_elbow: {type: sine, amplitude: 0.1}\n")
                .find("control.pd.setpoints.l_elbow: joint 'l_elbow' is not under the PD"),
            std::string::npos);
}

TEST(Simulation, FtOffsetTruthIsTheReadingsBiasWithoutTheNoise) {
  // Offset + drift + random walk and white noise on every F/T sensor: the sample's ft_offset is
  // exactly reading - truth - noise, so with the white noise off it is reading - truth; it
  // starts at the constant offset, its drift part is the rate times t, and the rest is a random
  // walk of the given density.
  Scenario s = LoadScenario(ScenarioPath("static_pose"));
  s.duration = 0.5;
  s.sensors.ft.offset = (Vec6() << 20, -30, 40, 1, -2, 3).finished();
  s.sensors.ft.drift.setConstant(1.0 / 60.0);
  s.sensors.ft.random_walk.setConstant(0.05);
  Simulation simulation(Icub(), s, &Shipped());
  double walk_max = 0.0;
  while (!simulation.done()) {
    ASSERT_EQ(simulation.Step(), core::Status::kOk);
    const SimSample& sample = simulation.sample();
    for (std::size_t k = 0; k < sample.ft.size(); ++k) {
      ASSERT_TRUE(Near(sample.ft[k] - simulation.truth().ft[k], sample.ft_offset[k], 1e-9)) << k;
      const Vec6 walk = sample.ft_offset[k] - s.sensors.ft.offset -
                        s.sensors.ft.drift * sample.t;
      if (sample.step == 0) {
        ASSERT_TRUE(Near(walk, Vec6::Zero(), 1e-12)) << "the walk starts at zero";
      }
      // 6 sigma of the walk at t bounds it (36 channels, 500 steps).
      ASSERT_LT(walk.cwiseAbs().maxCoeff(), 6.0 * 0.05 * std::sqrt(sample.t) + 1e-12);
      walk_max = std::max(walk_max, walk.cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(walk_max, 0.01) << "the random walk is in the truth";
  // With white noise on, reading - truth - ft_offset is that noise.
  s.sensors.ft.stddev.setConstant(0.2);
  Simulation noisy(Icub(), s, &Shipped());
  double sq = 0.0;
  int n = 0;
  while (!noisy.done()) {
    ASSERT_EQ(noisy.Step(), core::Status::kOk);
    const SimSample& sample = noisy.sample();
    const Vec6 e = sample.ft[0] - noisy.truth().ft[0] - sample.ft_offset[0];
    sq += e.squaredNorm();
    n += 6;
  }
  EXPECT_NEAR(std::sqrt(sq / n), 0.2, 0.02);
}

/// Runs a scenario for `steps` and returns every sample's bytes (for determinism).
std::string RunBytes(const Scenario& scenario, int steps) {
  Simulation simulation(Icub(), scenario, &Shipped());
  std::string bytes;
  auto append = [&](const auto& v) {
    bytes.append(reinterpret_cast<const char*>(v.data()),
                 static_cast<std::size_t>(v.size()) * sizeof(double));
  };
  for (int n = 0; n < steps; ++n) {
    EXPECT_EQ(simulation.Step(), core::Status::kOk);
    const SimSample& s = simulation.sample();
    append(s.q);
    append(s.dq);
    append(s.ddq);
    for (const Vec6& f : s.ft) {
      append(f);
    }
    append(s.imu_proper_acceleration);
    append(s.motor_encoder);
    append(simulation.truth().tau);
    append(simulation.truth().ft[0]);
  }
  return bytes;
}

TEST(Simulation, SameScenarioTwiceIsBitForBitIdentical) {
  const Scenario s = LoadScenario(Fixture("noisy_push.yaml"));
  const std::string a = RunBytes(s, 150);
  const std::string b = RunBytes(s, 150);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);
  Scenario other = s;
  other.sensors.seed = 8;
  EXPECT_FALSE(RunBytes(other, 150) == a) << "the seed must matter";
}

TEST(Simulation, StandingOnTheHullsTwiceIsBitForBitIdentical) {
  // Contacts on the mesh hulls (8 manifold points, the first Plant reads the meshes, the
  // second takes them from the per-process cache): the same bytes.
  Scenario s = LoadScenario(ScenarioPath("standing"));
  s.sensors.ft.stddev.setConstant(0.1);
  const std::string a = RunBytes(s, 300);
  const std::string b = RunBytes(s, 300);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);
}

TEST(Simulation, PushTruthIsTheScriptedWrenchAndItsJointProjection) {
  Scenario s = LoadScenario(ScenarioPath("push_left_hand"));
  s.duration = 0.6;
  Simulation simulation(Icub(), s, &Shipped());
  const core::Model& model = Icub();
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  int hand_slot = -1;
  for (std::size_t k = 0; k < simulation.truth_frames().size(); ++k) {
    if (simulation.truth_frames()[k] == hand) {
      hand_slot = static_cast<int>(k);
    }
  }
  ASSERT_GE(hand_slot, 0);
  core::Data data(model);
  core::Mat6X J(6, model.nq());
  bool checked = false;
  while (!simulation.done()) {
    ASSERT_EQ(simulation.Step(), core::Status::kOk);
    const SimSample& sample = simulation.sample();
    if (sample.t < 0.55) {
      continue;
    }
    // Full force from 0.5 s: 5 N down in world axes, at the hand frame's origin.
    const Mat3 R = simulation.plant().FramePoseWorld(hand).R;
    Vec6 expected = Vec6::Zero();
    expected.head<3>() = R.transpose() * Vec3(0, 0, -5.0);
    ASSERT_TRUE(Near(sample.push_wrench[0], expected, 1e-12));
    ASSERT_TRUE(Near(sample.external_wrench[hand_slot], expected, 1e-9));
    for (std::size_t k = 0; k < simulation.truth_frames().size(); ++k) {
      const FrameIndex f = simulation.truth_frames()[k];
      if (static_cast<int>(k) != hand_slot &&
          model.SubModelOfFrame(f) != model.SubModelOfFrame(0)) {
        ASSERT_TRUE(Near(sample.external_wrench[k], Vec6::Zero(), 1e-12));
      }
    }
    // tau_e = J^T F with the core model's Jacobian at the true q (an identity check).
    const PlantTruth& truth = simulation.truth();
    ASSERT_EQ(core::ForwardKinematics(model, &data, truth.q), core::Status::kOk);
    ASSERT_EQ(core::FrameJacobian(model, data, hand, core::JacobianFrame::kLocal, J),
              core::Status::kOk);
    ASSERT_TRUE(Near(truth.tau_external, VecX(J.transpose() * expected), 1e-9));
    checked = true;
  }
  EXPECT_TRUE(checked);
}

// Pokes (the localisation suite, docs/localisation.md): drawn on the link's collision surface,
// reachable, in the cone, in the force range; applied one at a time; the sample names the
// poke, and the truth's tau_e is J^T of a pure force at the poked point.
TEST(Simulation, PokesAreOnTheSurfaceReachableAndTheirTruthIsTheirForce) {
  Scenario s = LoadScenario(ScenarioPath("pokes_fixed"));
  s.pokes.per_link = 2;
  s.duration = s.pokes.start + 3 * (2 * s.pokes.ramp + s.pokes.hold + s.pokes.gap);
  Simulation simulation(Icub(), s, &Shipped());
  const core::Model& model = Icub();
  const auto& pokes = simulation.pokes();
  ASSERT_EQ(pokes.size(), 2 * s.pokes.links.size());
  const core::LinkSurfaces surfaces = core::LoadLinkSurfaces(model, model.source());
  core::Data data(model);
  VecX q0 = VecX::Zero(model.nq());
  for (const auto& [joint, value] : s.initial_pose) {
    q0[model.JointIndexOf(joint.name)] = value;
  }
  // The same seed draws the same pokes.
  const std::vector<DrawnPoke> again = DrawPokes(model, s.pokes, q0);
  ASSERT_EQ(again.size(), pokes.size());
  ASSERT_EQ(core::ForwardKinematics(model, &data, q0), core::Status::kOk);
  const double cos_cone = std::cos(s.pokes.cone_deg * M_PI / 180.0);
  for (std::size_t k = 0; k < pokes.size(); ++k) {
    const DrawnPoke& poke = pokes[k];
    EXPECT_EQ(model.frames()[poke.link].name, s.pokes.links[k % s.pokes.links.size()].name);
    const double f = poke.force.norm();
    EXPECT_GE(f, s.pokes.force_min);
    EXPECT_LE(f, s.pokes.force_max);
    EXPECT_GE(-poke.force.dot(poke.normal) / f, cos_cone - 1e-12) << k;
    EXPECT_DOUBLE_EQ(poke.profile.start,
                     s.pokes.start + static_cast<double>(k) * (2 * s.pokes.ramp + s.pokes.hold + s.pokes.gap));
    // On its link's surface: the line along the force crosses that surface at the point...
    const core::Frame& fr = model.frames()[poke.link];
    const core::LinkSurface& own = surfaces.links[surfaces.surface_of_frame[poke.link]];
    const Vec3 p_body = fr.X_body_frame.Apply(poke.point);
    const Vec3 d_body = fr.X_body_frame.R * poke.force.normalized();
    EXPECT_TRUE(core::CrossesWithin(own, p_body, d_body, -1e-9, 1e-9)) << k;
    // ...and nothing of the robot lies behind it within `reach` (a finger gets there).
    const core::Transform& X = data.X_base_body[fr.body];
    for (const core::LinkSurface& other : surfaces.links) {
      const core::Transform& Y = data.X_base_body[other.body];
      const Vec3 p = Y.R.transpose() * (X.Apply(p_body) - Y.p);
      const Vec3 d = Y.R.transpose() * (X.R * d_body);
      EXPECT_FALSE(core::CrossesWithin(other, p, d, -s.pokes.reach, -1e-6)) << k << other.link;
    }
    EXPECT_TRUE(Near(again[k].point, poke.point, 0.0));
    EXPECT_TRUE(Near(again[k].force, poke.force, 0.0));
  }
  core::Mat6X J(6, model.nq());
  int at_full = 0;
  int quiet = 0;
  while (!simulation.done()) {
    ASSERT_EQ(simulation.Step(), core::Status::kOk);
    const SimSample& sample = simulation.sample();
    const PlantTruth& truth = simulation.truth();
    if (sample.poke < 0) {
      ++quiet;
      EXPECT_TRUE(Near(truth.tau_external, VecX::Zero(model.nq()), 1e-12)) << sample.t;
      continue;
    }
    const DrawnPoke& poke = pokes[static_cast<std::size_t>(sample.poke)];
    const double scale = poke.profile.Scale(sample.t);
    ASSERT_GT(scale, 0.0);
    ASSERT_TRUE(Near(sample.poke_force, VecX(scale * poke.force), 1e-12));
    at_full += scale == 1.0 ? 1 : 0;
    // tau_e = J^T F, F the pure force at the point (link frame), at the true q.
    Vec6 F;
    F << sample.poke_force, poke.point.cross(sample.poke_force);
    ASSERT_EQ(core::ForwardKinematics(model, &data, truth.q), core::Status::kOk);
    ASSERT_EQ(core::FrameJacobian(model, data, poke.link, core::JacobianFrame::kLocal, J),
              core::Status::kOk);
    ASSERT_TRUE(Near(truth.tau_external, VecX(J.transpose() * F), 1e-9)) << sample.t;
  }
  EXPECT_GT(at_full, 500);  // three holds of 0.25 s
  EXPECT_GT(quiet, 300);    // before the first and between the pokes
}

TEST(Scenario, BadPokesNameTheKey) {
  const std::string head = "duration: 1.0\nbase: {mode: fixed}\n";
  EXPECT_NE(ScenarioError(head + "pokes: {links: [l_forearm], per_link: 1, cone_deg: 95}\n")
                .find("s.yaml:3:52: pokes.cone_deg"),
            std::string::npos)
      << ScenarioError(head + "pokes: {links: [l_forearm], per_link: 1, cone_deg: 95}\n");
  EXPECT_NE(ScenarioError(head + "pokes: {per_link: 2}\n").find("pokes need links"),
            std::string::npos);
  // A massless frame has no collision geometry: it cannot be poked.
  const std::string no_geometry =
      ScenarioError(head + "pokes: {links: [l_forearm, l_sole], per_link: 1}\n");
  EXPECT_NE(no_geometry.find("pokes.links[1]"), std::string::npos) << no_geometry;
  EXPECT_NE(no_geometry.find("'l_sole' has no collision geometry"), std::string::npos)
      << no_geometry;
  EXPECT_NE(ScenarioError(head + "pokes: {links: [l_forarm], per_link: 1}\n")
                .find("no frame (link) 'l_forarm'"),
            std::string::npos);
}

TEST(Simulation, StandingContactTruthBalancesBulletsMomentum) {
  // A standing robot pushed sideways at the base: the contact wrenches from Bullet's impulses
  // (normal and friction), the push and gravity must equal the rate of change of the whole
  // robot's momentum (central differences of Bullet's link velocities).
  Scenario s = LoadScenario(ScenarioPath("standing"));
  s.duration = 0.6;
  Push push;
  push.frame = {"root_link", "test"};
  push.force = Vec3(0.0, 15.0, 0.0);
  push.world_axes = true;
  push.start = 0.3;
  push.ramp = 0.05;
  push.duration = 0.2;
  s.pushes.push_back(push);
  Simulation simulation(Icub(), s, &Shipped());
  const core::Model& model = Icub();
  const Plant& plant = simulation.plant();
  const double dt = plant.time_step();
  auto momentum = [&] {
    Vec6 h = Vec6::Zero();
    for (BodyIndex b = 0; b < model.nbodies(); ++b) {
      h += plant.BodyMomentumWorld(b);
    }
    return h;
  };
  std::vector<Vec6> H{momentum()};
  std::vector<Vec6> W;
  std::vector<double> normal;
  const FrameIndex root = model.FrameIndexOf("root_link");
  while (!simulation.done()) {
    ASSERT_EQ(simulation.Step(), core::Status::kOk);
    const PlantTruth& truth = simulation.truth();
    Vec6 w = Vec6::Zero();
    double fz = 0.0;
    for (BodyIndex b = 0; b < model.nbodies(); ++b) {
      const Vec6 F = truth.contact_wrench[b] + truth.applied_wrench[b];
      const Transform X = plant.FramePoseWorld(model.FrameIndexOf(model.bodies()[b].name));
      const Vec3 f = X.R * F.head<3>();
      w.head<3>() += f;
      w.tail<3>() += X.R * F.tail<3>() + X.p.cross(f);
      fz += (X.R * truth.contact_wrench[b].head<3>()).z();
      const double m = model.bodies()[b].inertia.mass;
      w.head<3>() += m * Vec3(0, 0, -9.81);
      w.tail<3>() += plant.BodyComWorld(b).cross(m * Vec3(0, 0, -9.81));
    }
    (void)root;
    // A floating base needs nothing from the world but the contacts and the push.
    ASSERT_TRUE(Near(truth.base_wrench, Vec6::Zero(), 1e-6));
    W.push_back(w);
    normal.push_back(fz);
    H.push_back(momentum());
  }
  // (BodyComWorld above is the state after the step: the gravity moment is off by dt * v, far
  // below the tolerance.)
  const double weight = model.total_mass() * 9.81;
  EXPECT_NEAR(normal[250], weight, 0.01 * weight) << "the soles carry the weight at rest";
  double max_force_error = 0.0;
  double max_moment_error = 0.0;
  // From 0.1 s: the first steps settle the contacts. The step's own difference: semi-implicit
  // Euler changes the momentum by exactly dt times the step's forces (taken at the step's
  // start positions), while the rigid hull contacts' total force varies from step to step by a
  // few N (Gauss-Seidel redistributing it over the manifold points), which a central
  // difference would average over two steps.
  double max_step_change = 0.0;
  for (std::size_t n = 100; n + 1 < H.size(); ++n) {
    const Vec6 dH = (H[n + 1] - H[n]) / dt;
    max_step_change = std::max(max_step_change, (W[n] - W[n - 1]).head<3>().cwiseAbs().maxCoeff());
    max_force_error = std::max(max_force_error, (dH - W[n]).head<3>().cwiseAbs().maxCoeff());
    max_moment_error = std::max(max_moment_error, (dH - W[n]).tail<3>().cwiseAbs().maxCoeff());
  }
  EXPECT_LT(max_force_error, 0.5) << "N, against a 15 N push and a 324 N weight";
  EXPECT_LT(max_moment_error, 0.3) << "N m";
  std::cout << "largest step-to-step change of the total external force: " << max_step_change
            << " N\n";
  EXPECT_GT(simulation.plant().truth().contact_points, 3);
}

// The compliant floor is tested exactly in compliance_test.cpp (F/k, W/k).

TEST(Simulation, ImuAtRestReadsMinusGravityInItsFrameAndNoiseIsSeeded) {
  Scenario s = LoadScenario(ScenarioPath("static_pose"));
  s.duration = 0.4;
  s.sensors.accelerometer.stddev.setConstant(0.1);
  s.sensors.accelerometer.offset = Vec3(0.2, 0.0, 0.0);
  Simulation simulation(Icub(), s, &Shipped());
  EXPECT_EQ(Icub().frames()[simulation.imu_frame()].name, "imu_frame");
  Vec3 mean = Vec3::Zero();
  Vec3 sq = Vec3::Zero();
  Vec3 truth = Vec3::Zero();
  int n = 0;
  while (!simulation.done()) {
    ASSERT_EQ(simulation.Step(), core::Status::kOk);
    const Vec3 a = simulation.sample().imu_proper_acceleration;
    const Mat3 R = simulation.plant().FramePoseWorld(simulation.imu_frame()).R;
    truth = R.transpose() * Vec3(0, 0, 9.81);
    mean += a - truth;
    sq += (a - truth).cwiseAbs2();
    ++n;
    EXPECT_LT(simulation.sample().imu_angular_velocity.norm(), 1e-9);
  }
  mean /= n;
  const Vec3 stddev = (sq / n - mean.cwiseAbs2()).cwiseSqrt();
  EXPECT_TRUE(Near(mean, Vec3(0.2, 0, 0), 0.03)) << "the offset, within 4 sigma of the mean";
  EXPECT_TRUE(Near(stddev, Vec3::Constant(0.1), 0.015));
}

/// |tau / u| at f, from the DFT of the samples (the empirical transfer-function estimate).
double Gain(const std::vector<double>& u, const std::vector<double>& tau, double dt, double f) {
  std::complex<double> U = 0.0;
  std::complex<double> T = 0.0;
  for (std::size_t n = 0; n < u.size(); ++n) {
    const std::complex<double> e = std::polar(1.0, -2.0 * M_PI * f * dt * static_cast<double>(n));
    U += u[n] * e;
    T += tau[n] * e;
  }
  return std::abs(T / U);
}

/// Runs an elbow chirp and returns the frequency of the largest |tau/u| over [f_lo, f_hi].
double ElbowPeak(const Scenario& scenario, double f_lo, double f_hi) {
  Simulation simulation(Icub(), scenario, &Shipped());
  const core::JointIndex elbow = Icub().JointIndexOf("l_elbow");
  const int motor = simulation.actuators()->FindMotor("l_elbow");
  const Program& program = scenario.voltages.at(0).program;
  std::vector<double> u;
  std::vector<double> tau;
  while (!simulation.done()) {
    EXPECT_EQ(simulation.Step(), core::Status::kOk);
    const SimSample& s = simulation.sample();
    if (s.t >= program.start && s.t < program.start + program.duration) {
      u.push_back(s.voltage[motor]);
      tau.push_back(simulation.truth().tau[elbow]);
    }
  }
  auto detrend = [](std::vector<double>* x) {
    double mean = 0.0;
    for (double v : *x) {
      mean += v;
    }
    mean /= static_cast<double>(x->size());
    for (double& v : *x) {
      v -= mean;
    }
  };
  detrend(&u);
  detrend(&tau);
  double best_f = 0.0;
  double best = 0.0;
  for (double f = f_lo; f <= f_hi + 1e-9; f += 0.25) {
    const double g = Gain(u, tau, scenario.time_step, f);
    if (g > best) {
      best = g;
      best_f = f;
    }
  }
  return best_f;
}

TEST(Simulation, ElbowResonanceFromAShortChirpIsNearFiveHertz) {
  Scenario s = LoadScenario(ScenarioPath("elbow_chirp"));
  Program& p = s.voltages.at(0).program;
  p.frequency = 2.5;
  p.frequency_end = 8.0;
  p.start = 0.2;
  p.duration = 2.0;
  s.duration = 2.2;
  const double peak = ElbowPeak(s, 3.0, 7.5);
  EXPECT_GE(peak, 4.0);
  EXPECT_LE(peak, 6.0);
}

// The full identification of the paper: the shipped scenario, 1 -> 13 Hz over 12 s (12.5k steps,
// under a second without logging).
TEST(Simulation, ElbowResonanceFromTheFullChirpIsNearFiveHertz) {
  const Scenario s = LoadScenario(ScenarioPath("elbow_chirp"));
  const double peak = ElbowPeak(s, 1.5, 12.5);
  EXPECT_GE(peak, 4.0);
  EXPECT_LE(peak, 6.0);
}

}  // namespace
}  // namespace wbe::sim
