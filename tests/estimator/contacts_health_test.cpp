// Ill-posed contact sets (setup errors and cycle refusals), sensor health (NaN, saturation,
// stale, wrong length), offset calibration and noise propagation.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "estimator_test_util.hpp"

namespace wbe::core::test {
namespace {

using ::testing::HasSubstr;

std::string LeftArmName(const Model& model) {
  return model.submodels()[model.SubModelOfFrame(model.FrameIndexOf("l_hand"))].name;
}

std::vector<Contact> WithLeftArm(const Model& model, std::vector<Contact> left_arm) {
  std::vector<Contact> c = WrenchContacts(model, {"root_link", "r_hand", "l_sole", "r_sole"});
  c.insert(c.end(), left_arm.begin(), left_arm.end());
  return c;
}

TEST(EstimatorIllPosed, TwoPureForcesLeaveTheirSqueezeUnknown) {
  // Two pure forces at distinct points: 6 unknowns but rank 5 (equal and opposite forces along
  // the line joining the points change nothing). Refused, naming the sub-model and contacts.
  const Model& model = Icub(4);
  EstimatorOptions options;
  options.contacts = WithLeftArm(model, {{model.FrameIndexOf("l_hand"), ContactKind::kForce},
                                         {model.FrameIndexOf("l_forearm"), ContactKind::kForce}});
  const std::string what = ConstructionError(model, options);
  EXPECT_THAT(what, HasSubstr("sub-model '" + LeftArmName(model) + "'"));
  EXPECT_THAT(what, HasSubstr("l_hand (force)"));
  EXPECT_THAT(what, HasSubstr("l_forearm (force)"));
  EXPECT_THAT(what, HasSubstr("6 unknowns but rank 5"));
  EXPECT_THAT(what, HasSubstr("links " + LeftArmName(model)));
}

TEST(EstimatorIllPosed, TwoForcesAtOnePointAndAParallelDirection) {
  const Model& model = Icub(4);
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  EstimatorOptions options;
  options.contacts =
      WithLeftArm(model, {{hand, ContactKind::kForce}, {hand, ContactKind::kForce}});
  EXPECT_THAT(ConstructionError(model, options), HasSubstr("6 unknowns but rank 3"));
  // A directed force at the point of a pure force adds nothing.
  options.contacts = WithLeftArm(
      model, {{hand, ContactKind::kForce}, {hand, ContactKind::kForceDirection, Vec3::UnitX()}});
  EXPECT_THAT(ConstructionError(model, options), HasSubstr("4 unknowns but rank 3"));
}

TEST(EstimatorIllPosed, TooManyUnknownsNoContactTwoFramesUnknownFrame) {
  const Model& model = Icub(4);
  EstimatorOptions options;
  options.contacts = WithLeftArm(model, {{model.FrameIndexOf("l_hand"), ContactKind::kWrench},
                                         {model.FrameIndexOf("l_forearm"),
                                          ContactKind::kForceDirection, Vec3::UnitZ()}});
  std::string what = ConstructionError(model, options);
  EXPECT_THAT(what, HasSubstr("with 7 unknowns"));
  EXPECT_THAT(what, HasSubstr(LeftArmName(model)));

  // A sub-model with no contact.
  what = ConstructionError(model, OptionsWithFrames({"root_link", "r_hand", "l_sole", "r_sole"}));
  EXPECT_THAT(what, HasSubstr("sub-model '" + LeftArmName(model) + "'"));
  EXPECT_THAT(what, HasSubstr("no contact frame"));
  options.contacts = WrenchContacts(model, {"root_link", "r_hand", "l_sole", "r_sole"});
  EXPECT_THAT(ConstructionError(model, options), HasSubstr("has no contact"));

  // Two frames for one sub-model; an unknown frame; nothing at all.
  what = ConstructionError(model, OptionsWithFrames({"root_link", "l_hand", "l_forearm",
                                                     "r_hand", "l_sole", "r_sole"}));
  EXPECT_THAT(what, HasSubstr("two contact frames, 'l_hand' and 'l_forearm'"));
  what = ConstructionError(model, OptionsWithFrames({"root_link", "l_hand", "r_hand", "l_sole",
                                                     "r_sole", "l_nose"}));
  EXPECT_THAT(what, HasSubstr("'l_nose' is not a link or frame"));
  what = ConstructionError(model, EstimatorOptions{});
  EXPECT_THAT(what, HasSubstr("no contacts"));
  EXPECT_THAT(what, HasSubstr(LeftArmName(model)));
}

TEST(EstimatorIllPosed, SetContactsRefusesAndKeepsTheOldSet) {
  const Model& model = Icub(4);
  Estimator estimator(model, OptionsWithFrames(kFiveContacts));
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  const std::vector<Contact> bad =
      WithLeftArm(model, {{hand, ContactKind::kForce}, {model.FrameIndexOf("l_forearm"),
                                                        ContactKind::kForce}});
  EXPECT_EQ(estimator.SetContacts(bad), Status::kIllPosed);
  EXPECT_THAT(estimator.CheckContacts(bad), HasSubstr("rank 5"));
  EXPECT_EQ(estimator.CheckContacts(WrenchContacts(model, kFiveContacts)), "");
  ASSERT_EQ(estimator.contacts().size(), 5u);
  EXPECT_EQ(estimator.contacts()[1].frame, hand);
  std::vector<Contact> out_of_range = WrenchContacts(model, kFiveContacts);
  out_of_range[0].frame = 100000;
  EXPECT_EQ(estimator.SetContacts(out_of_range), Status::kBadIndex);
  std::vector<Contact> zero_direction = WithLeftArm(
      model, {{hand, ContactKind::kForceDirection, Vec3::Zero()}});
  EXPECT_EQ(estimator.SetContacts(zero_direction), Status::kIllPosed);
  EXPECT_THROW(estimator.SetContactFrames({"root_link", "l_hand"}), EstimatorError);
  // An ill-posed per-sample override rejects that sample only.
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(5);
  const State state = RandomState(model, rng);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
  FillInput(state, truth.readings, &in);
  in.contacts_override = bad;
  EXPECT_EQ(estimator.Estimate(in, &out), Status::kIllPosed);
  for (std::size_t s = 0; s < out.submodel_health.size(); ++s) {
    EXPECT_EQ(out.submodel_health[s], SubModelHealth::kRejected);
  }
  EXPECT_EQ(MaxAbs(out.joint_torques), 0.0);
  in.contacts_override = {};
  EXPECT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-9);
}

// ---------------------------------------------------------------------------------------------

struct HealthCase {
  const char* name;
  SensorHealth expected;
};

TEST(EstimatorHealth, FaultySensorWithholdsTheSubModelsItBounds) {
  const Model& model = Icub(4);
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.ft.assign(model.sensors().size(), FtPreprocessing{});
  const SensorIndex arm = model.SensorIndexOf("l_arm_ft");
  options.ft[arm].use_saturation = true;
  options.ft[arm].saturation = Vec6::Constant(150.0);
  Estimator estimator(model, options);
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(71);
  const State state = RandomState(model, rng);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);

  const SubModelIndex arm_piece = model.SubModelOfFrame(model.FrameIndexOf("l_hand"));
  const SubModelIndex torso = model.bodies()[0].submodel;
  // Joints between the base and the left hand.
  std::vector<bool> left_path(model.nq(), false);
  for (BodyIndex b = model.frames()[model.FrameIndexOf("l_hand")].body; b > 0;
       b = model.bodies()[b].parent) {
    if (model.bodies()[b].kind == BodyJointKind::kMoving) {
      left_path[model.bodies()[b].joint] = true;
    }
  }

  for (const HealthCase& hc : {HealthCase{"nan", SensorHealth::kNonFinite},
                               HealthCase{"saturated", SensorHealth::kSaturated},
                               HealthCase{"stale", SensorHealth::kStale},
                               HealthCase{"short", SensorHealth::kBadSize}}) {
    SCOPED_TRACE(hc.name);
    FillInput(state, truth.readings, &in);
    in.t = 10.0;
    std::fill(in.ft_time.begin(), in.ft_time.end(), 10.0);
    std::fill(in.ft_length.begin(), in.ft_length.end(), 6);
    const std::string name = hc.name;
    if (name == "nan") {
      in.ft[arm][4] = std::numeric_limits<double>::quiet_NaN();
    } else if (name == "saturated") {
      in.ft[arm][1] = 150.0;
    } else if (name == "stale") {
      in.ft_time[arm] = 10.0 - 0.0051;  // stale_after = 5 ms
    } else {
      in.ft_length[arm] = 5;
    }
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    EXPECT_EQ(out.sensor_health[arm], hc.expected);
    for (SensorIndex i = 0; i < static_cast<SensorIndex>(model.sensors().size()); ++i) {
      if (i != arm) {
        EXPECT_EQ(out.sensor_health[i], SensorHealth::kOk);
      }
    }
    for (SubModelIndex s = 0; s < static_cast<SubModelIndex>(model.submodels().size()); ++s) {
      const bool bounded = s == arm_piece || s == torso;  // the torso holds the other side
      EXPECT_EQ(out.submodel_valid[s], !bounded) << model.submodels()[s].name;
      EXPECT_EQ(out.submodel_health[s],
                bounded ? SubModelHealth::kInvalidSensor : SubModelHealth::kOk);
    }
    for (std::size_t c = 0; c < out.contacts.size(); ++c) {
      const SubModelIndex s = model.SubModelOfFrame(out.contacts[c].frame);
      const int k = ContactIndex(truth.contacts, out.contacts[c].frame);
      if (s == arm_piece || s == torso) {
        EXPECT_EQ(out.contact_wrenches[c], Vec6::Zero());  // withheld
      } else {
        EXPECT_LT((out.contact_wrenches[c] - truth.wrenches[k]).norm(), 1e-9);  // unaffected
      }
    }
    for (int j = 0; j < model.nq(); ++j) {
      EXPECT_EQ(out.joint_valid[j], !left_path[j]) << model.joints()[j].name;
      if (left_path[j]) {
        EXPECT_EQ(out.joint_torques[j], 0.0);
        EXPECT_EQ(out.external_joint_torques[j], 0.0);
      } else {
        EXPECT_NEAR(out.joint_torques[j], truth.tau[j], 1e-9);
        EXPECT_NEAR(out.external_joint_torques[j], truth.tau_e[j], 1e-9);
      }
    }
  }
  // Healthy again: everything back.
  FillInput(state, truth.readings, &in);
  std::fill(in.ft_time.begin(), in.ft_time.end(), 10.0);
  std::fill(in.ft_length.begin(), in.ft_length.end(), 6);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-9);
  EXPECT_TRUE(std::all_of(out.joint_valid.begin(), out.joint_valid.end(), [](bool v) { return v; }));
}

TEST(EstimatorHealth, BadSampleIsRejectedWithEverythingFlagged) {
  const Model& model = Icub(4);
  Estimator estimator(model, OptionsWithFrames(kFiveContacts));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(72);
  const State state = RandomState(model, rng);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
  FillInput(state, truth.readings, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);

  EstimatorInput bad = in;
  bad.ft.pop_back();
  EXPECT_EQ(estimator.Estimate(bad, &out), Status::kBadSize);
  EXPECT_EQ(out.sensor_health[0], SensorHealth::kBadSize);
  EXPECT_FALSE(out.submodel_valid[0]);
  EXPECT_EQ(MaxAbs(out.joint_torques), 0.0);
  EXPECT_FALSE(out.joint_valid[0]);

  bad = in;
  bad.q[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(estimator.Estimate(bad, &out), Status::kNonFinite);
  bad = in;
  bad.imu.angular_velocity.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(estimator.Estimate(bad, &out), Status::kNonFinite);
  bad = in;
  bad.dq.resize(3);
  EXPECT_EQ(estimator.Estimate(bad, &out), Status::kBadSize);
  EstimatorOutput wrong;  // not from MakeOutput
  EXPECT_EQ(estimator.Estimate(in, &wrong), Status::kBadSize);

  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-9);
}

TEST(EstimatorIllPosed, NearlyParallelDirectedForcesAtOnePoint) {
  const Model& model = Icub(4);
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  EstimatorOptions options;
  options.contacts = WithLeftArm(
      model, {{hand, ContactKind::kForceDirection, Vec3::UnitX()},
              {hand, ContactKind::kForceDirection, Vec3(1.0, 1e-12, 0.0)}});
  EXPECT_THAT(ConstructionError(model, options), HasSubstr("2 unknowns but rank 1"));
}

TEST(EstimatorHealth, ConfigurationSingularityIsFlaggedNotGuessed) {
  // A directed force at the hand plus a pure force at the forearm: well posed unless the
  // directed force's line passes through the forearm origin, which depends on the wrist angles.
  // Choose the direction that makes it pass there at one configuration q_s.
  const Model& model = Icub(4);
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  const FrameIndex forearm = model.FrameIndexOf("l_forearm");
  std::mt19937 rng(73);
  const State singular = RandomState(model, rng);
  Data data(model);
  ASSERT_EQ(ForwardKinematics(model, &data, singular.q), Status::kOk);
  const Transform X_hand = FramePose(model, data, hand);
  const Vec3 line = X_hand.R.transpose() * (FramePose(model, data, forearm).p - X_hand.p);
  ASSERT_GT(line.norm(), 0.02);
  const std::vector<Contact> contacts = WithLeftArm(
      model, {{hand, ContactKind::kForceDirection, line.normalized()},
              {forearm, ContactKind::kForce}});
  EstimatorOptions options;
  options.contacts = contacts;
  Estimator estimator(model, options);  // fine at a generic configuration
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  const SubModelIndex arm = model.SubModelOfFrame(hand);
  // Elsewhere: exact.
  const State generic = RandomState(model, rng);
  Truth truth = MakeTruth(model, generic, contacts, rng);
  FillInput(generic, truth.readings, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_EQ(out.submodel_health[arm], SubModelHealth::kOk);
  EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-8);
  // At q_s: withheld and flagged.
  truth = MakeTruth(model, singular, contacts, rng);
  FillInput(singular, truth.readings, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_FALSE(out.submodel_valid[arm]);
  EXPECT_EQ(out.submodel_health[arm], SubModelHealth::kSingular);
  EXPECT_EQ(out.contact_wrenches[ContactIndex(out.contacts, hand)], Vec6::Zero());
  EXPECT_FALSE(out.joint_valid[model.JointIndexOf("l_elbow")]);
  EXPECT_TRUE(out.joint_valid[model.JointIndexOf("r_elbow")]);
}

// ---------------------------------------------------------------------------------------------

TEST(EstimatorCalibration, RecoversInjectedOffsetsOnItsBase) {
  const Model& model = Icub(4);
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  Estimator estimator(model, options);
  EstimatorInput in = estimator.MakeInput();
  std::mt19937 rng(81);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec6> injected(model.sensors().size());
  for (Vec6& o : injected) {
    o = Vec6::NullaryExpr([&] { return 5.0 * u(rng); });
  }
  estimator.BeginOffsetCalibration();  // robot held by its base, limbs free
  for (int k = 0; k < 8; ++k) {
    const State state = RandomState(model, rng, 0.3);  // moving a little is fine
    const Truth truth = MakeTruth(model, state, WrenchContacts(model, {"root_link"}), rng);
    std::vector<Vec6> raw = truth.readings;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      raw[i] += injected[i];
    }
    FillInput(state, raw, &in);
    ASSERT_EQ(estimator.AddCalibrationSample(in), Status::kOk);
  }
  const std::vector<Vec6> offsets = estimator.FinishOffsetCalibration();
  ASSERT_EQ(offsets.size(), injected.size());
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    EXPECT_LT((offsets[i] - injected[i]).norm(), 1e-9) << model.sensors()[i].name;
  }
  EXPECT_EQ(estimator.offsets()[2], offsets[2]);
  // Installed: raw readings with the offsets now estimate exactly.
  EstimatorOutput out = estimator.MakeOutput();
  const State state = RandomState(model, rng);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
  std::vector<Vec6> raw = truth.readings;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    raw[i] += injected[i];
  }
  FillInput(state, raw, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-9);

  // Saved and loaded as plain vectors.
  Estimator fresh(model, options);
  fresh.SetOffsets(offsets);
  EstimatorOutput out2 = fresh.MakeOutput();
  ASSERT_EQ(fresh.Estimate(in, &out2), Status::kOk);
  EXPECT_LT(MaxAbs(out2.joint_torques - truth.tau), 1e-9);
  EXPECT_THROW(fresh.SetOffsets(std::vector<Vec6>(2)), EstimatorError);
}

TEST(EstimatorCalibration, StandingOnOneFootWithCalibrationMatrixAndTemperature) {
  const Model& model = Icub(4);
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.ft.assign(model.sensors().size(), FtPreprocessing{});
  std::mt19937 rng(82);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (FtPreprocessing& p : options.ft) {
    p.use_calibration = true;
    p.calibration = Mat6::Identity() + 0.05 * Mat6::NullaryExpr([&] { return u(rng); });
    p.temperature_coefficient = Vec6::NullaryExpr([&] { return 0.1 * u(rng); });
    p.reference_temperature = 30.0;
  }
  Estimator estimator(model, options);
  EstimatorInput in = estimator.MakeInput();
  std::vector<Vec6> injected(model.sensors().size());
  for (Vec6& o : injected) {
    o = Vec6::NullaryExpr([&] { return 3.0 * u(rng); });
  }
  const Contact l_sole{model.FrameIndexOf("l_sole"), ContactKind::kWrench, Vec3::UnitZ()};
  estimator.BeginOffsetCalibration(std::span<const Contact>(&l_sole, 1));
  auto raw_from = [&](const std::vector<Vec6>& readings, double temperature) {
    // reading = C raw - offset - k (T - T_ref)  =>  raw = C^-1 (reading + offset + k dT)
    std::vector<Vec6> raw(readings.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const FtPreprocessing& p = options.ft[i];
      raw[i] = p.calibration.inverse() *
               (readings[i] + injected[i] +
                p.temperature_coefficient * (temperature - p.reference_temperature));
    }
    return raw;
  };
  for (int k = 0; k < 5; ++k) {
    State state = RandomState(model, rng, 0.0);
    state.base = BaseMotion::Fixed(Vec3(0, 0, -9.81));
    // Truth: the left sole alone holds the robot (no base contact).
    Data data(model);
    VecX tau(model.nq());
    ASSERT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, {}, tau), Status::kOk);
    const Vec6 F = FramePose(model, data, l_sole.frame).ForceToChild(data.base_wrench);
    const std::vector<ExternalWrench> ext = {{l_sole.frame, F}};
    ASSERT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, ext, tau), Status::kOk);
    std::vector<Vec6> readings(model.sensors().size());
    for (std::size_t i = 0; i < readings.size(); ++i) {
      ASSERT_EQ(SensorWrench(model, data, static_cast<SensorIndex>(i), &readings[i]), Status::kOk);
    }
    const double temperature = 30.0 + 10.0 * u(rng);
    FillInput(state, raw_from(readings, temperature), &in);
    std::fill(in.ft_temperature.begin(), in.ft_temperature.end(), temperature);
    ASSERT_EQ(estimator.AddCalibrationSample(in), Status::kOk);
  }
  const std::vector<Vec6> offsets = estimator.FinishOffsetCalibration();
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    EXPECT_LT((offsets[i] - injected[i]).norm(), 1e-9) << model.sensors()[i].name;
  }
}

TEST(EstimatorCalibration, NeedsAValidSamplePerSensorAndAWellPosedCondition) {
  const Model& model = Icub(4);
  Estimator estimator(model, OptionsWithFrames(kFiveContacts));
  EXPECT_EQ(estimator.AddCalibrationSample(estimator.MakeInput()), Status::kNotComputed);
  estimator.BeginOffsetCalibration();
  EstimatorInput in = estimator.MakeInput();
  in.ft[1][0] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(estimator.AddCalibrationSample(in), Status::kOk);
  try {
    (void)estimator.FinishOffsetCalibration();
    FAIL() << "expected EstimatorError";
  } catch (const EstimatorError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(model.sensors()[1].name + " (last: non_finite)"));
  }
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  const std::vector<Contact> one_point = {{hand, ContactKind::kForce}, {hand, ContactKind::kForce}};
  EXPECT_THROW(estimator.BeginOffsetCalibration(one_point), EstimatorError);
}

// ---------------------------------------------------------------------------------------------

TEST(EstimatorNoise, ErrorGrowsLinearlyWithReadingNoise) {
  // The estimate is affine in the readings, so a noise pattern scaled by k moves every output
  // by exactly k times as much; over random patterns the RMS error is proportional to sigma.
  const Model& model = Icub(4);
  Estimator estimator(model, OptionsWithFrames(kFiveContacts));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(91);
  std::normal_distribution<double> normal(0.0, 1.0);
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  const FrameIndex sole = model.FrameIndexOf("l_sole");
  const std::vector<double> sigmas = {0.05, 0.1, 0.2, 0.5, 1.0};
  const int samples = 200;
  std::vector<double> hand_force_rms, sole_force_rms, tau_rms;
  for (double sigma : sigmas) {
    double hf = 0.0, sf = 0.0, te = 0.0;
    int tau_terms = 0;
    for (int k = 0; k < samples; ++k) {
      const State state = RandomState(model, rng, 0.5);
      const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
      std::vector<Vec6> noisy = truth.readings;
      for (Vec6& r : noisy) {
        // sigma [N] on the forces, sigma/10 [N m] on the moments.
        for (int a = 0; a < 6; ++a) {
          r[a] += (a < 3 ? sigma : 0.1 * sigma) * normal(rng);
        }
      }
      FillInput(state, noisy, &in);
      ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
      const int h = ContactIndex(out.contacts, hand);
      const int s = ContactIndex(out.contacts, sole);
      hf += (out.contact_wrenches[h].head<3>() -
             truth.wrenches[ContactIndex(truth.contacts, hand)].head<3>()).squaredNorm();
      sf += (out.contact_wrenches[s].head<3>() -
             truth.wrenches[ContactIndex(truth.contacts, sole)].head<3>()).squaredNorm();
      te += (out.external_joint_torques - truth.tau_e).squaredNorm();
      tau_terms += model.nq();
    }
    hand_force_rms.push_back(std::sqrt(hf / samples));
    sole_force_rms.push_back(std::sqrt(sf / samples));
    tau_rms.push_back(std::sqrt(te / tau_terms));
  }
  // Least-squares line through the origin and the relative spread of error/sigma.
  auto check = [&](const std::vector<double>& err, const char* what) {
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t i = 0; i < sigmas.size(); ++i) {
      sxy += sigmas[i] * err[i];
      sxx += sigmas[i] * sigmas[i];
    }
    const double slope = sxy / sxx;
    for (std::size_t i = 0; i < sigmas.size(); ++i) {
      EXPECT_NEAR(err[i] / sigmas[i], slope, 0.12 * slope) << what << " sigma " << sigmas[i];
    }
    std::cout << "[noise] " << what << ": " << slope << " per N of force noise (moments sigma/10)\n";
    RecordProperty(what, std::to_string(slope));
    return slope;
  };
  const double hand_slope = check(hand_force_rms, "l_hand force RMS error [N]");
  check(sole_force_rms, "l_sole force RMS error [N]");
  check(tau_rms, "tau_e RMS error per joint [N m]");
  // One sensor's noise maps onto one contact: the hand force error is about the sensor's own
  // (about sqrt(3) sigma for the three axes), not amplified.
  EXPECT_GT(hand_slope, 1.0);
  EXPECT_LT(hand_slope, 4.0);

  // Exact linearity for one fixed pattern.
  const State state = RandomState(model, rng, 0.5);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
  std::vector<Vec6> pattern(truth.readings.size());
  for (Vec6& p : pattern) {
    p = Vec6::NullaryExpr([&] { return normal(rng); });
  }
  VecX first_error;
  for (double k : {1.0, 3.0}) {
    std::vector<Vec6> noisy = truth.readings;
    for (std::size_t i = 0; i < noisy.size(); ++i) {
      noisy[i] += k * pattern[i];
    }
    FillInput(state, noisy, &in);
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    const VecX error = out.joint_torques - truth.tau;
    if (k == 1.0) {
      first_error = error;
    } else {
      EXPECT_LT(MaxAbs(error - 3.0 * first_error), 1e-9);
      EXPECT_GT(MaxAbs(first_error), 1e-3);
    }
  }
}

}  // namespace
}  // namespace wbe::core::test
