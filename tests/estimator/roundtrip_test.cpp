// Round trips with ground truth on iCubGenova04: contact wrenches, tau_e and joint torques
// recovered to 1e-9 from F/T readings the core model predicts; the invariant
// tau + tau_e = inverse dynamics; the static weight; several contacts per sub-model; the IMU
// away from the base; the F/T sign convention.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimator_test_util.hpp"

namespace wbe::core::test {
namespace {

constexpr double kTol = 1e-9;

void ExpectMatchesTruth(const Model& model, const Truth& truth, const EstimatorOutput& out,
                        const std::string& what) {
  ASSERT_EQ(out.contact_wrenches.size(), truth.contacts.size()) << what;
  for (std::size_t i = 0; i < truth.contacts.size(); ++i) {
    // The estimator keeps the contacts in the order they were given.
    const auto k = i;
    ASSERT_EQ(out.contacts[k].frame, truth.contacts[i].frame) << what;
    ASSERT_EQ(out.contacts[k].kind, truth.contacts[i].kind) << what;
    EXPECT_LT((out.contact_wrenches[k] - truth.wrenches[i]).cwiseAbs().maxCoeff(), kTol)
        << what << ": contact " << model.frames()[truth.contacts[i].frame].name
        << "\n estimated " << out.contact_wrenches[k].transpose() << "\n truth     "
        << truth.wrenches[i].transpose();
  }
  EXPECT_LT(MaxAbs(out.external_joint_torques - truth.tau_e), kTol) << what << ": tau_e";
  EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), kTol) << what << ": joint torques";
  for (std::size_t s = 0; s < out.submodel_valid.size(); ++s) {
    EXPECT_TRUE(out.submodel_valid[s]) << what;
    EXPECT_EQ(out.submodel_health[s], SubModelHealth::kOk) << what;
  }
  for (std::size_t j = 0; j < out.joint_valid.size(); ++j) {
    EXPECT_TRUE(out.joint_valid[j]) << what;
  }
}

/// Estimates `trials` seeded random samples with ground truth for `contacts` (the ones
/// `options` sets up) and checks each against it; `extra(truth, out)` adds a test's own checks.
template <typename Extra>
void ExpectRoundTrips(const Model& model, const EstimatorOptions& options,
                      const std::vector<Contact>& contacts, unsigned seed, int trials,
                      Extra&& extra) {
  Estimator estimator(model, options);
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    const State state = RandomState(model, rng);
    const Truth truth = MakeTruth(model, state, contacts, rng);
    FillInput(state, truth.readings, &in);
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    ExpectMatchesTruth(model, truth, out, "trial " + std::to_string(trial));
    extra(truth, out);
  }
}

void ExpectRoundTrips(const Model& model, const std::vector<std::string>& frames, unsigned seed,
                      int trials) {
  ExpectRoundTrips(model, OptionsWithFrames(frames), WrenchContacts(model, frames), seed, trials,
                   [](const Truth&, const EstimatorOutput&) {});
}

TEST(EstimatorRoundTrip, FourSensorsFiveContacts) {
  const Model& model = Icub(4);
  ASSERT_EQ(model.sensors().size(), 4u);
  ASSERT_EQ(model.submodels().size(), 5u);
  ExpectRoundTrips(model, OptionsWithFrames(kFiveContacts), WrenchContacts(model, kFiveContacts),
                   11, 20, [](const Truth& truth, const EstimatorOutput& out) {
                     // The estimator reports the base motion it used: here the input itself.
                     EXPECT_EQ(out.base.proper_acceleration,
                               truth.state.base.proper_acceleration);
                   });
}

TEST(EstimatorRoundTrip, SixSensorsSevenContacts) {
  const Model& model = Icub(6);
  ASSERT_EQ(model.sensors().size(), 6u);
  ASSERT_EQ(model.submodels().size(), 7u);
  // The lower-leg pieces between the thigh and the foot sensors get their own contact.
  EXPECT_NE(model.SubModelOfFrame(model.FrameIndexOf("l_lower_leg")),
            model.SubModelOfFrame(model.FrameIndexOf("l_sole")));
  ExpectRoundTrips(model, kSevenContacts, 12, 20);
}

TEST(EstimatorRoundTrip, ContactsAwayFromTheBaseLinkInTheTorso) {
  // The base piece's contact need not be the base link: a chest wrench carries the robot.
  const Model& model = Icub(4);
  const std::vector<std::string> frames = {"chest", "l_hand", "r_hand", "l_sole", "r_sole"};
  ExpectRoundTrips(model, OptionsWithFrames(frames), WrenchContacts(model, frames), 13, 5,
                   [](const Truth&, const EstimatorOutput& out) {
                     // The chest is above the torso joints: their tau_e is not zero.
                     EXPECT_GT(MaxAbs(out.external_joint_torques), 1e-3);
                   });
}

TEST(EstimatorInvariant, TorquesPlusExternalTorquesEqualInverseDynamicsForAnyReadings) {
  for (int nsensors : {4, 6}) {
    const Model& model = Icub(nsensors);
    Estimator estimator(model,
                        OptionsWithFrames(nsensors == 4 ? kFiveContacts : kSevenContacts));
    EstimatorInput in = estimator.MakeInput();
    EstimatorOutput out = estimator.MakeOutput();
    std::mt19937 rng(21 + nsensors);
    std::uniform_real_distribution<double> u(-60.0, 60.0);
    Data data(model);
    VecX tau_id(model.nq());
    for (int trial = 0; trial < 10; ++trial) {
      const State state = RandomState(model, rng);
      std::vector<Vec6> readings(model.sensors().size());
      for (Vec6& r : readings) {
        r = Vec6::NullaryExpr([&] { return u(rng); });
      }
      FillInput(state, readings, &in);
      ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
      ASSERT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, {}, tau_id),
                Status::kOk);
      EXPECT_LT(MaxAbs(out.joint_torques + out.external_joint_torques - tau_id), kTol)
          << nsensors << " sensors, trial " << trial;
      // And the joint torques are RNEA with the estimated wrenches applied.
      std::vector<ExternalWrench> external;
      for (std::size_t c = 0; c < out.contacts.size(); ++c) {
        external.push_back({out.contacts[c].frame, out.contact_wrenches[c]});
      }
      VecX tau(model.nq());
      ASSERT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, external, tau),
                Status::kOk);
      EXPECT_LT(MaxAbs(out.joint_torques - tau), kTol);
    }
  }
}

/// The composite centre of mass and mass of every body in a subtree, base coordinates.
void SubtreeMass(const Model& model, const Data& data, BodyIndex root, double* mass,
                 Vec3* com_base) {
  *mass = 0.0;
  Vec3 moment = Vec3::Zero();
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    bool inside = false;
    for (BodyIndex a = b; a != kNone; a = model.bodies()[a].parent) {
      inside = inside || a == root;
    }
    if (!inside) {
      continue;
    }
    const SpatialInertia& I = model.bodies()[b].inertia;
    *mass += I.mass;
    moment += I.mass * data.X_base_body[b].Apply(I.com());
  }
  *com_base = moment / *mass;
}

TEST(EstimatorStatic, BaseContactCarriesTheRobotsWeight) {
  const Model& model = Icub(4);
  EXPECT_NEAR(model.total_mass(), 33.06, 0.05);
  Estimator estimator(model, OptionsWithFrames(kFiveContacts));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(31);
  Data data(model);
  for (int trial = 0; trial < 4; ++trial) {
    State state = RandomState(model, rng, 0.0);  // at rest, upright base
    state.base = BaseMotion::Fixed(Vec3(0, 0, -9.81));
    // Only the base touches the world: the readings are those of RNEA with no contact.
    const Truth truth = MakeTruth(model, state, WrenchContacts(model, {"root_link"}), rng);
    FillInput(state, truth.readings, &in);
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    ASSERT_EQ(ForwardKinematics(model, &data, state.q), Status::kOk);
    double mass = 0.0;
    Vec3 com = Vec3::Zero();
    SubtreeMass(model, data, 0, &mass, &com);
    EXPECT_NEAR(mass, model.total_mass(), 1e-9);
    const Vec3 weight_support(0.0, 0.0, mass * 9.81);
    const int base = ContactIndex(out.contacts, model.FrameIndexOf("root_link"));
    const Vec6& F = out.contact_wrenches[base];
    EXPECT_LT((F.head<3>() - weight_support).norm(), kTol) << F.transpose();
    EXPECT_LT((F.tail<3>() - com.cross(weight_support)).norm(), kTol) << F.transpose();
    for (std::size_t c = 0; c < out.contacts.size(); ++c) {
      if (static_cast<int>(c) != base) {
        EXPECT_LT(out.contact_wrenches[c].norm(), kTol);
      }
    }
    EXPECT_LT(MaxAbs(out.external_joint_torques), kTol);
  }
}

TEST(EstimatorConvention, ResetLimbReadsMinusItsDistalWeightInItsChildFrame) {
  // Pins the F/T convention the estimator implements, built here by hand from the URDF's
  // words and not from core::SensorWrench: child_to_parent, so at rest each reading is the
  // wrench the distal part's weight exerts on the proximal part, about the measurement origin,
  // in the measurement frame; rotated to the world its force is (0, 0, -m_below g).
  const Model& model = Icub(6);
  Estimator estimator(model, OptionsWithFrames(kSevenContacts));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  const State state = RestingState(model);
  Data data(model);
  ASSERT_EQ(ForwardKinematics(model, &data, state.q), Status::kOk);
  std::vector<Vec6> readings(model.sensors().size());
  std::map<std::string, double> mass_below;
  for (std::size_t i = 0; i < model.sensors().size(); ++i) {
    const FtSensor& s = model.sensors()[i];
    ASSERT_TRUE(s.child_is_tree_child);
    ASSERT_EQ(s.direction, FtDirection::kChildToParent);
    double mass = 0.0;
    Vec3 com = Vec3::Zero();
    SubtreeMass(model, data, s.body, &mass, &com);
    mass_below[s.name] = mass;
    const Vec3 g(0.0, 0.0, -9.81);
    const Transform X = FramePose(model, data, s.frame);
    const Vec3 f_base = mass * g;                   // what the distal part pushes with
    const Vec3 n_base = (com - X.p).cross(f_base);  // about the measurement origin
    readings[i].head<3>() = X.R.transpose() * f_base;
    readings[i].tail<3>() = X.R.transpose() * n_base;
  }
  // The masses the shared notes list (thigh 4.735 kg, arm 1.935 kg, foot 0.383 kg).
  EXPECT_NEAR(mass_below["l_leg_ft"], 4.735, 0.001);
  EXPECT_NEAR(mass_below["l_arm_ft"], 1.935, 0.001);
  EXPECT_NEAR(mass_below["l_foot_ft"], 0.383, 0.001);
  // Core's prediction agrees with the hand-built one.
  std::mt19937 rng(1);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, {"root_link"}), rng);
  for (std::size_t i = 0; i < readings.size(); ++i) {
    EXPECT_LT((truth.readings[i] - readings[i]).norm(), 1e-9)
        << model.sensors()[i].name << "\n core " << truth.readings[i].transpose()
        << "\n hand " << readings[i].transpose();
  }
  // The estimator reads them as no contact except the base carrying the weight.
  FillInput(state, readings, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  for (std::size_t c = 0; c < out.contacts.size(); ++c) {
    if (out.contacts[c].frame != 0) {
      EXPECT_LT(out.contact_wrenches[c].norm(), 1e-9) << model.frames()[out.contacts[c].frame].name;
    } else {
      EXPECT_NEAR(out.contact_wrenches[c][2], model.total_mass() * 9.81, 1e-9);
    }
  }
  // Flipping one reading's sign is a wrench of twice the limb's weight at the hand.
  const SensorIndex arm = model.SensorIndexOf("l_arm_ft");
  in.ft[arm] = -readings[arm];
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  const int hand = ContactIndex(out.contacts, model.FrameIndexOf("l_hand"));
  const Transform X_hand = FramePose(model, data, model.FrameIndexOf("l_hand"));
  const Vec3 f_world = X_hand.R * out.contact_wrenches[hand].head<3>();
  EXPECT_NEAR(f_world.z(), 2.0 * mass_below["l_arm_ft"] * 9.81, 1e-9);
}

TEST(EstimatorMultiContact, ForceAndForceOfKnownDirectionOnTheLeftArm) {
  const Model& model = Icub(4);
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  const FrameIndex forearm = model.FrameIndexOf("l_forearm");
  ASSERT_EQ(model.SubModelOfFrame(hand), model.SubModelOfFrame(forearm));
  std::vector<Contact> contacts = WrenchContacts(model, {"root_link", "r_hand", "l_sole", "r_sole"});
  contacts.push_back({hand, ContactKind::kForce, Vec3::UnitZ()});
  contacts.push_back({forearm, ContactKind::kForceDirection, Vec3(0.3, -0.5, 0.8).normalized()});
  EstimatorOptions options;
  options.contacts = contacts;
  ExpectRoundTrips(model, options, contacts, 41, 10, [&](const Truth&, const EstimatorOutput& out) {
    // A pure force has no moment about its frame's origin.
    EXPECT_EQ(out.contact_wrenches[ContactIndex(out.contacts, hand)].tail<3>(), Vec3::Zero());
  });
}

TEST(EstimatorMultiContact, ThreeForcesOfKnownDirectionAndAForce) {
  // 6 unknowns on the right arm: a force at the hand and three directed forces on the forearm
  // and hand frames.
  const Model& model = Icub(4);
  std::vector<Contact> contacts = WrenchContacts(model, {"root_link", "l_hand", "l_sole", "r_sole"});
  contacts.push_back({model.FrameIndexOf("r_hand"), ContactKind::kForce, Vec3::UnitZ()});
  contacts.push_back({model.FrameIndexOf("r_forearm"), ContactKind::kForceDirection, Vec3::UnitX()});
  contacts.push_back({model.FrameIndexOf("r_forearm"), ContactKind::kForceDirection, Vec3::UnitY()});
  contacts.push_back({model.FrameIndexOf("r_forearm_skin_0"), ContactKind::kForceDirection,
                      Vec3(0.2, 0.9, -0.4).normalized()});
  EstimatorOptions options;
  options.contacts = contacts;
  // Generic geometry: accepted, and exact.
  ExpectRoundTrips(model, options, contacts, 42, 5, [](const Truth&, const EstimatorOutput&) {});
}

TEST(EstimatorContacts, SetContactsSwitchesBetweenSamplesAndOverridesApplyOnce) {
  const Model& model = Icub(4);
  Estimator estimator(model, OptionsWithFrames(kFiveContacts));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(51);
  const std::vector<Contact> elbows = WrenchContacts(
      model, {"root_link", "l_forearm", "r_forearm", "l_sole", "r_sole"});
  ASSERT_EQ(estimator.SetContacts(elbows), Status::kOk);
  ASSERT_EQ(estimator.contacts().size(), 5u);
  State state = RandomState(model, rng);
  Truth truth = MakeTruth(model, state, elbows, rng);
  FillInput(state, truth.readings, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  ExpectMatchesTruth(model, truth, out, "after SetContacts");
  // A per-sample override, then back to the set contacts.
  const std::vector<Contact> hands = WrenchContacts(model, kFiveContacts);
  state = RandomState(model, rng);
  truth = MakeTruth(model, state, hands, rng);
  FillInput(state, truth.readings, &in);
  in.contacts_override = hands;
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  ExpectMatchesTruth(model, truth, out, "override");
  in.contacts_override = {};
  truth = MakeTruth(model, state, elbows, rng);
  FillInput(state, truth.readings, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  ExpectMatchesTruth(model, truth, out, "after the override");
}

TEST(EstimatorImu, ImuInTheHeadAndOnTheWaistRecoverTheBaseMotion) {
  const Model& model = Icub(4);
  for (const std::string frame : {"head_imu_0", "root_link_ems_gyro_eb5", "l_hand"}) {
    SCOPED_TRACE(frame);
    EstimatorOptions options = OptionsWithFrames(kFiveContacts);
    options.imu_frame = model.FrameIndexOf(frame);
    Estimator estimator(model, options);
    EstimatorInput in = estimator.MakeInput();
    EstimatorOutput out = estimator.MakeOutput();
    std::mt19937 rng(61);
    Data data(model);
    for (int trial = 0; trial < 5; ++trial) {
      const State state = RandomState(model, rng);
      const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
      FillInput(state, truth.readings, &in);
      // What an IMU at `frame` reads when the base moves as state.base.
      ASSERT_EQ(ForwardKinematics(model, &data, state.q, state.dq, state.ddq, state.base),
                Status::kOk);
      const Vec6 V = FrameVelocity(model, data, options.imu_frame);
      const Vec6 A = FrameProperAcceleration(model, data, options.imu_frame);
      in.imu.proper_acceleration = A.head<3>();
      in.imu.angular_velocity = V.tail<3>();
      in.imu.angular_acceleration = A.tail<3>();
      ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
      EXPECT_LT((out.base.proper_acceleration - state.base.proper_acceleration).norm(), 1e-10);
      EXPECT_LT((out.base.angular_velocity - state.base.angular_velocity).norm(), 1e-12);
      EXPECT_LT((out.base.angular_acceleration - state.base.angular_acceleration).norm(), 1e-10);
      ExpectMatchesTruth(model, truth, out, frame + " trial " + std::to_string(trial));
    }
  }
}

TEST(EstimatorCopy, CopiesAreIndependent) {
  const Model& model = Icub(4);
  Estimator a(model, OptionsWithFrames(kFiveContacts));
  Estimator b = a;
  ASSERT_EQ(b.SetContacts(WrenchContacts(model, {"root_link", "l_forearm", "r_hand", "l_sole",
                                                 "r_sole"})),
            Status::kOk);
  EXPECT_EQ(a.contacts()[1].frame, model.FrameIndexOf("l_hand"));
  EXPECT_EQ(b.contacts()[1].frame, model.FrameIndexOf("l_forearm"));
}

}  // namespace
}  // namespace wbe::core::test
