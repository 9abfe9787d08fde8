// The per-limb view (EstimatorOptions::limbs -> EstimatorOutput::limbs): each limb's values are
// the whole-body vectors at its joints, validity follows the sub-models, and bad joint groups
// are setup errors naming the limb and the joint.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <set>

#include "estimator_test_util.hpp"
#include "icub_limbs.hpp"

namespace wbe::core::test {
namespace {

using ::testing::HasSubstr;
using wbe::test::IcubLimbs;  // config/icub.yaml's limbs

EstimatorOptions LimbOptions(std::vector<LimbSpec> limbs) {
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.limbs = std::move(limbs);
  return options;
}

/// Every limb entry equals the whole-body entry of its joint, exactly (they are copies).
void ExpectLimbsSliceWholeBody(const EstimatorOutput& out, const std::string& what) {
  for (const LimbOutput& limb : out.limbs) {
    ASSERT_EQ(limb.joint_torques.size(), static_cast<Eigen::Index>(limb.joints.size())) << what;
    for (std::size_t i = 0; i < limb.joints.size(); ++i) {
      const JointIndex j = limb.joints[i];
      const auto k = static_cast<Eigen::Index>(i);
      EXPECT_EQ(limb.joint_torques[k], out.joint_torques[j]) << what << ": " << limb.name;
      EXPECT_EQ(limb.external_joint_torques[k], out.external_joint_torques[j])
          << what << ": " << limb.name;
      EXPECT_EQ(limb.joint_valid[i], out.joint_valid[j]) << what << ": " << limb.name;
    }
  }
}

TEST(EstimatorLimbs, EachLimbIsTheWholeBodyVectorsAtItsJoints) {
  const Model& model = Icub(4);
  const std::vector<LimbSpec> specs = IcubLimbs();
  Estimator estimator(model, LimbOptions(specs));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();

  // Names, order and joint indices as given; together the six limbs are every joint once.
  ASSERT_EQ(out.limbs.size(), specs.size());
  std::multiset<JointIndex> all;
  for (std::size_t l = 0; l < specs.size(); ++l) {
    EXPECT_EQ(out.limbs[l].name, specs[l].name);
    ASSERT_EQ(out.limbs[l].joints.size(), specs[l].joints.size());
    for (std::size_t i = 0; i < specs[l].joints.size(); ++i) {
      EXPECT_EQ(out.limbs[l].joints[i], model.JointIndexOf(specs[l].joints[i]));
      all.insert(out.limbs[l].joints[i]);
    }
  }
  EXPECT_EQ(static_cast<int>(all.size()), model.nq());
  EXPECT_EQ(static_cast<int>(std::set<JointIndex>(all.begin(), all.end()).size()), model.nq());

  std::mt19937 rng(301);
  for (int trial = 0; trial < 5; ++trial) {
    const State state = RandomState(model, rng);
    const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
    FillInput(state, truth.readings, &in);
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    const std::string what = "trial " + std::to_string(trial);
    ExpectLimbsSliceWholeBody(out, what);
    // And against the ground truth, joint by joint (the round-trip tolerance).
    for (const LimbOutput& limb : out.limbs) {
      for (std::size_t i = 0; i < limb.joints.size(); ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        EXPECT_NEAR(limb.joint_torques[k], truth.tau[limb.joints[i]], 1e-9) << what;
        EXPECT_NEAR(limb.external_joint_torques[k], truth.tau_e[limb.joints[i]], 1e-9) << what;
        EXPECT_TRUE(limb.joint_valid[i]) << what;
      }
    }
  }
}

TEST(EstimatorLimbs, FaultsAndRejectedSamplesShowInTheLimbs) {
  const Model& model = Icub(4);
  Estimator estimator(model, LimbOptions(IcubLimbs()));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(302);
  const State state = RandomState(model, rng);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
  FillInput(state, truth.readings, &in);

  // The left arm's sensor fails: the left hand's wrench is withheld, and with it the torques
  // of the joints on its path to the base (the left arm's and the torso's); the legs, the
  // right arm and the head do not depend on it.
  EstimatorInput faulty = in;
  faulty.ft[model.SensorIndexOf("l_arm_ft")][0] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(estimator.Estimate(faulty, &out), Status::kOk);
  ExpectLimbsSliceWholeBody(out, "left arm sensor NaN");
  for (const LimbOutput& limb : out.limbs) {
    const bool depends = limb.name == "left_arm" || limb.name == "torso";
    for (std::size_t i = 0; i < limb.joints.size(); ++i) {
      EXPECT_EQ(limb.joint_valid[i], !depends) << limb.name;
    }
  }
  const LimbOutput& left_arm = out.limbs[0];
  ASSERT_EQ(left_arm.name, "left_arm");
  EXPECT_EQ(MaxAbs(left_arm.joint_torques), 0.0);

  // A rejected sample: every limb zero and invalid, even after a good sample.
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  ASSERT_GT(MaxAbs(out.limbs[2].joint_torques), 0.0);
  EstimatorInput rejected = in;
  rejected.q[0] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(estimator.Estimate(rejected, &out), Status::kNonFinite);
  for (const LimbOutput& limb : out.limbs) {
    EXPECT_EQ(MaxAbs(limb.joint_torques), 0.0) << limb.name;
    EXPECT_EQ(MaxAbs(limb.external_joint_torques), 0.0) << limb.name;
    for (std::size_t i = 0; i < limb.joints.size(); ++i) {
      EXPECT_FALSE(limb.joint_valid[i]) << limb.name;
    }
  }
}

TEST(EstimatorLimbs, AnOutputShapedForOtherLimbsIsRefused) {
  const Model& model = Icub(4);
  Estimator with_limbs(model, LimbOptions(IcubLimbs()));
  Estimator without(model, LimbOptions({}));
  EstimatorInput in = with_limbs.MakeInput();
  std::mt19937 rng(303);
  const State state = RandomState(model, rng);
  FillInput(state, MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng).readings,
            &in);
  EstimatorOutput plain = without.MakeOutput();
  EXPECT_TRUE(plain.limbs.empty());
  EXPECT_EQ(without.Estimate(in, &plain), Status::kOk);
  EXPECT_EQ(with_limbs.Estimate(in, &plain), Status::kBadSize);
  EstimatorOutput shaped = with_limbs.MakeOutput();
  shaped.limbs[4].joint_torques.resize(2);
  EXPECT_EQ(with_limbs.Estimate(in, &shaped), Status::kBadSize);

  // A limb with no joints is allowed (a config's `[]`), and a copy keeps the limbs.
  std::vector<LimbSpec> specs = IcubLimbs();
  specs[5].joints.clear();
  const Estimator original(model, LimbOptions(specs));
  Estimator copy = original;
  EstimatorOutput out = copy.MakeOutput();
  ASSERT_EQ(out.limbs.size(), 6u);
  EXPECT_TRUE(out.limbs[5].joints.empty());
  EXPECT_EQ(copy.Estimate(in, &out), Status::kOk);
  ExpectLimbsSliceWholeBody(out, "copy");
}

TEST(EstimatorLimbs, BadJointGroupsNameTheLimbAndTheJoint) {
  const Model& model = Icub(4);
  std::vector<LimbSpec> specs = IcubLimbs();
  specs[0].joints[3] = "l_elbw";
  std::string what = ConstructionError(model, LimbOptions(specs));
  EXPECT_THAT(what, HasSubstr("limb 'left_arm': unknown joint 'l_elbw'"));
  EXPECT_THAT(what, HasSubstr(model.source()));

  // A fixed joint is not a moving joint either.
  specs = IcubLimbs();
  specs[5].joints.push_back("root_link_ems_gyro_eb5_fixed_joint");
  EXPECT_THAT(ConstructionError(model, LimbOptions(specs)),
              HasSubstr("limb 'head': unknown joint 'root_link_ems_gyro_eb5_fixed_joint'"));

  // A joint in two limbs, and twice in one.
  specs = IcubLimbs();
  specs[4].joints.push_back("neck_pitch");
  specs[1].joints.push_back("r_elbow");
  what = ConstructionError(model, LimbOptions(specs));
  EXPECT_THAT(what, HasSubstr("limb 'head': joint 'neck_pitch' is already in limb 'torso'"));
  EXPECT_THAT(what, HasSubstr("limb 'right_arm': joint 'r_elbow' is already in limb 'right_arm'"));

  // Repeated and empty limb names; every problem is listed, one a line.
  specs = IcubLimbs();
  specs.push_back({"torso", {}});
  specs.push_back({"", {}});
  what = ConstructionError(model, LimbOptions(specs));
  EXPECT_THAT(what, HasSubstr("limb 'torso' is given twice (limbs #4 and #6)"));
  EXPECT_THAT(what, HasSubstr("limb #7 has an empty name"));
  EXPECT_THAT(what, HasSubstr("\n"));

  EXPECT_EQ(ConstructionError(model, LimbOptions(IcubLimbs())), "");
}

}  // namespace
}  // namespace wbe::core::test
