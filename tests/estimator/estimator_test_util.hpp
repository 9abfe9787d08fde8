#pragma once
/// Helpers for the estimator tests: the official iCubGenova04 (loaded once per process),
/// seeded random states, and ground truth synthesised with the core model (RNEA with known
/// contact wrenches, then SensorWrench for the F/T readings).

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::core::test {

inline const std::vector<std::string> kFourSensors = {"l_arm_ft", "r_arm_ft", "l_leg_ft",
                                                      "r_leg_ft"};
inline const std::vector<std::string> kFiveContacts = {"root_link", "l_hand", "r_hand",
                                                       "l_sole", "r_sole"};
inline const std::vector<std::string> kSevenContacts = {
    "root_link", "l_hand", "r_hand", "l_lower_leg", "r_lower_leg", "l_sole", "r_sole"};

/// iCubGenova04 with 4 (the proximal ones) or 6 (every) F/T sensors, loaded once.
inline const Model& Icub(int nsensors) {
  static std::map<int, std::unique_ptr<Model>> cache;
  auto it = cache.find(nsensors);
  if (it == cache.end()) {
    ModelOptions options;
    if (nsensors == 4) {
      options.sensors = kFourSensors;
    }
    it = cache
             .emplace(nsensors, std::make_unique<Model>(Model::FromUrdfFile(
                                    resolver::ResolveRobotModel("iCubGenova04"), options)))
             .first;
  }
  return *it->second;
}

inline EstimatorOptions OptionsWithFrames(const std::vector<std::string>& frames) {
  EstimatorOptions options;
  options.default_contact_frames = frames;
  return options;
}

/// A random robot state: q within the joint limits, dq, ddq, and a moving base.
struct State {
  VecX q, dq, ddq;
  BaseMotion base;
};

inline State RandomState(const Model& model, std::mt19937& rng, double motion = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  const int n = model.nq();
  s.q.resize(n);
  for (int j = 0; j < n; ++j) {
    const Joint& joint = model.joints()[j];
    const double t = 0.5 * (u(rng) + 1.0);
    s.q[j] = joint.has_position_limits ? joint.lower + t * (joint.upper - joint.lower)
                                       : 3.0 * u(rng);
  }
  s.dq = VecX::NullaryExpr(n, [&] { return motion * u(rng); });
  s.ddq = VecX::NullaryExpr(n, [&] { return 2.0 * motion * u(rng); });
  s.base.proper_acceleration = Vec3(0.0, 0.0, 9.81) + 2.0 * motion * Vec3(u(rng), u(rng), u(rng));
  s.base.angular_velocity = motion * Vec3(u(rng), u(rng), u(rng));
  s.base.angular_acceleration = 2.0 * motion * Vec3(u(rng), u(rng), u(rng));
  return s;
}

inline State RestingState(const Model& model) {
  State s;
  s.q = VecX::Zero(model.nq());
  s.dq = VecX::Zero(model.nq());
  s.ddq = VecX::Zero(model.nq());
  s.base = BaseMotion::Fixed(Vec3(0.0, 0.0, -9.81));
  return s;
}

/// A random wrench of the contact's kind, in the contact frame.
inline Vec6 RandomContactWrench(const Contact& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec6 F = Vec6::Zero();
  switch (c.kind) {
    case ContactKind::kWrench:
      F << 40 * u(rng), 40 * u(rng), 40 * u(rng), 4 * u(rng), 4 * u(rng), 4 * u(rng);
      break;
    case ContactKind::kForce:
      F.head<3>() = 40.0 * Vec3(u(rng), u(rng), u(rng));
      break;
    case ContactKind::kForceDirection:
      F.head<3>() = 40.0 * u(rng) * c.direction;
      break;
  }
  return F;
}

/// Ground truth: every contact's wrench (the one in the base's sub-model, which must be a full
/// wrench, balances the rest), the joint torques of RNEA with those wrenches, tau_e from the
/// core Jacobians, the no-contact inverse dynamics and the F/T readings.
struct Truth {
  State state;
  std::vector<Contact> contacts;
  std::vector<Vec6> wrenches;  ///< per contact, contact frame
  VecX tau;                    ///< RNEA with the contacts applied
  VecX tau_id;                 ///< RNEA with no external wrench
  VecX tau_e;                  ///< sum_c J_c^T F_c
  std::vector<Vec6> readings;  ///< per model.sensors()
};

inline Truth MakeTruth(const Model& model, const State& state, std::vector<Contact> contacts,
                       std::mt19937& rng) {
  Truth t;
  t.state = state;
  t.contacts = std::move(contacts);
  Data data(model);
  const int n = model.nq();
  int base_contact = -1;
  for (std::size_t i = 0; i < t.contacts.size(); ++i) {
    if (model.SubModelOfFrame(t.contacts[i].frame) == model.bodies()[0].submodel) {
      EXPECT_EQ(base_contact, -1) << "MakeTruth wants one contact in the base sub-model";
      EXPECT_EQ(t.contacts[i].kind, ContactKind::kWrench);
      base_contact = static_cast<int>(i);
    }
  }
  std::vector<ExternalWrench> external;
  t.wrenches.resize(t.contacts.size());
  for (std::size_t i = 0; i < t.contacts.size(); ++i) {
    if (static_cast<int>(i) == base_contact) {
      continue;
    }
    t.wrenches[i] = RandomContactWrench(t.contacts[i], rng);
    external.push_back({t.contacts[i].frame, t.wrenches[i]});
  }
  VecX tau(n);
  EXPECT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, external, tau),
            Status::kOk);
  if (base_contact >= 0) {
    // The base-piece contact supplies whatever the base still needs.
    const Transform X = FramePose(model, data, t.contacts[base_contact].frame);
    t.wrenches[base_contact] = X.ForceToChild(data.base_wrench);
    external.push_back({t.contacts[base_contact].frame, t.wrenches[base_contact]});
  }
  t.tau.resize(n);
  EXPECT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, external, t.tau),
            Status::kOk);
  if (base_contact >= 0) {
    EXPECT_LT(data.base_wrench.norm(), 1e-9) << "the base contact should balance the robot";
  }
  t.readings.resize(model.sensors().size());
  for (std::size_t i = 0; i < model.sensors().size(); ++i) {
    EXPECT_EQ(SensorWrench(model, data, static_cast<SensorIndex>(i), &t.readings[i]),
              Status::kOk);
  }
  t.tau_e = VecX::Zero(n);
  Mat6X J(6, n);
  for (std::size_t i = 0; i < t.contacts.size(); ++i) {
    EXPECT_EQ(FrameJacobian(model, data, t.contacts[i].frame, JacobianFrame::kLocal, J),
              Status::kOk);
    t.tau_e += J.transpose() * t.wrenches[i];
  }
  t.tau_id.resize(n);
  EXPECT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, {}, t.tau_id),
            Status::kOk);
  return t;
}

inline std::vector<Contact> WrenchContacts(const Model& model,
                                           const std::vector<std::string>& frames) {
  std::vector<Contact> out;
  for (const std::string& f : frames) {
    out.push_back(Contact{model.FrameIndexOf(f), ContactKind::kWrench, Vec3::UnitZ()});
  }
  return out;
}

/// Fills an estimator input from a state and readings (IMU at the base).
inline void FillInput(const State& s, const std::vector<Vec6>& readings, EstimatorInput* in) {
  in->q = s.q;
  in->dq = s.dq;
  in->ddq = s.ddq;
  in->imu = s.base;
  in->ft = readings;
}

/// The EstimatorError message the constructor throws for `options`, "" when it accepts them.
inline std::string ConstructionError(const Model& model, const EstimatorOptions& options) {
  try {
    Estimator estimator(model, options);
  } catch (const EstimatorError& e) {
    return e.what();
  }
  return "";
}

inline double MaxAbs(const VecX& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

/// Index of the contact on `frame` in the estimator's contact list.
inline int ContactIndex(const std::vector<Contact>& contacts, FrameIndex frame) {
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    if (contacts[i].frame == frame) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace wbe::core::test
