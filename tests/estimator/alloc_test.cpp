// The per-sample path (Estimate, SetContacts) never allocates, with or without the per-limb
// view. The shared counter (tests/common/heap_counter.hpp) replaces every global operator new
// and, with WBE_TEST_WRAP_MALLOC, wraps the malloc family (Eigen allocates with malloc).

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "common/heap_counter.hpp"
#include "estimator_test_util.hpp"

namespace wbe::core::test {
namespace {

using ::wbe::test::Allocations;

TEST(EstimatorAllocations, CounterSeesAllocations) {
  // The counter works: a vector and an Eigen dynamic vector are both seen.
  EXPECT_GT(Allocations([] {
              std::vector<int> v(10);
              (void)v;
            }),
            0);
#if defined(WBE_TEST_WRAP_MALLOC)
  static_assert(::wbe::test::kCountsMalloc);
  EXPECT_GT(Allocations([] {
              VecX v = VecX::Zero(64);
              (void)v;
            }),
            0);
#endif
}

TEST(EstimatorAllocations, EstimateAndSetContactsNeverAllocate) {
  const Model& model = Icub(4);
  std::mt19937 rng(121);
  const std::vector<Contact> five = WrenchContacts(model, kFiveContacts);
  std::vector<Contact> multi = WrenchContacts(model, {"root_link", "r_hand", "l_sole", "r_sole"});
  multi.push_back({model.FrameIndexOf("l_hand"), ContactKind::kForce, Vec3::UnitZ()});
  multi.push_back({model.FrameIndexOf("l_forearm"), ContactKind::kForceDirection,
                   Vec3(0.3, -0.5, 0.8).normalized()});
  std::vector<Contact> ill = WrenchContacts(model, {"root_link", "r_hand", "l_sole", "r_sole"});
  ill.push_back({model.FrameIndexOf("l_hand"), ContactKind::kForce, Vec3::UnitZ()});
  ill.push_back({model.FrameIndexOf("l_forearm"), ContactKind::kForce, Vec3::UnitZ()});

  struct Mode {
    const char* name;
    EstimatorOptions options;
  };
  std::vector<Mode> modes;
  modes.push_back({"input derivatives, IMU at the base", OptionsWithFrames(kFiveContacts)});
  {
    EstimatorOptions o = OptionsWithFrames(kFiveContacts);
    o.derivatives = DerivativeSource::kEstimate;
    o.imu_frame = model.FrameIndexOf("head_imu_0");
    o.ft.assign(model.sensors().size(), FtPreprocessing{});
    for (FtPreprocessing& p : o.ft) {
      p.use_calibration = true;
      p.use_saturation = true;
      p.saturation = Vec6::Constant(1e4);
      p.temperature_coefficient = Vec6::Constant(0.01);
      p.lowpass_cutoff_hz = 30.0;
    }
    modes.push_back({"derivative estimate, head IMU, full preprocessing", o});
  }
  {
    // The per-limb view: two limbs, one crossing sub-models (arm and torso joints).
    EstimatorOptions o = OptionsWithFrames(kFiveContacts);
    o.limbs = {{"left_arm", {"l_shoulder_pitch", "l_elbow", "l_wrist_yaw"}},
               {"mixed", {"torso_yaw", "r_knee", "neck_roll"}}};
    modes.push_back({"per-limb view", o});
  }
  {
    // Contact localisation on every sub-model but the base's (random wrenches: mostly
    // not_point, some located), with the per-limb view.
    EstimatorOptions o = OptionsWithFrames(kFiveContacts);
    o.localisation.surfaces = std::make_shared<const LinkSurfaces>(
        LoadLinkSurfaces(model, resolver::ResolveRobotModel("iCubGenova04")));
    for (const char* frame : {"l_hand", "r_hand", "l_sole", "r_sole"}) {
      o.localisation.sub_models.push_back(
          model.submodels()[static_cast<std::size_t>(model.SubModelOfFrame(model.FrameIndexOf(frame)))]
              .name);
    }
    o.localisation.consistency_tolerance = 1e9;  // every line is cast
    o.limbs = {{"left_arm", {"l_shoulder_pitch", "l_elbow", "l_wrist_yaw"}}};
    modes.push_back({"contact localisation", o});
  }
  for (Mode& mode : modes) {
    SCOPED_TRACE(mode.name);
    Estimator estimator(model, mode.options);
    EstimatorInput in = estimator.MakeInput();
    EstimatorOutput out = estimator.MakeOutput();
    const State state = RandomState(model, rng);
    const Truth truth = MakeTruth(model, state, five, rng);
    FillInput(state, truth.readings, &in);
    std::fill(in.ft_time.begin(), in.ft_time.end(), 0.0);
    EstimatorInput faulty = in;
    faulty.ft[0][2] = std::numeric_limits<double>::quiet_NaN();
    EstimatorInput rejected = in;
    rejected.q[0] = std::numeric_limits<double>::quiet_NaN();
    EstimatorInput overridden = in;
    overridden.contacts_override = multi;
    EstimatorInput bad_override = in;
    bad_override.contacts_override = ill;
    Status s1 = Status::kOk, s2 = Status::kOk, s3 = Status::kOk, s4 = Status::kOk;
    Status s5 = Status::kOk, s6 = Status::kOk, s7 = Status::kOk, s8 = Status::kOk;
    const long n = Allocations([&] {
      for (int k = 0; k < 3; ++k) {
        in.t = faulty.t = k * 0.001;
        s1 = estimator.Estimate(in, &out);
        s2 = estimator.Estimate(faulty, &out);
        s3 = estimator.Estimate(rejected, &out);
        s4 = estimator.Estimate(overridden, &out);
        s5 = estimator.Estimate(bad_override, &out);
        s6 = estimator.SetContacts(multi);
        s7 = estimator.SetContacts(ill);
        s8 = estimator.SetContacts(five);
        estimator.ResetFilters();
      }
    });
    EXPECT_EQ(n, 0);
    EXPECT_EQ(s1, Status::kOk);
    EXPECT_EQ(s2, Status::kOk);
    EXPECT_EQ(s3, Status::kNonFinite);
    EXPECT_EQ(s4, Status::kOk);
    EXPECT_EQ(s5, Status::kIllPosed);
    EXPECT_EQ(s6, Status::kOk);
    EXPECT_EQ(s7, Status::kIllPosed);
    EXPECT_EQ(s8, Status::kOk);
    // And the last estimate is still right (input derivatives only: the filter was reset).
    // (Not with localisation: these random wrenches are no point forces.)
    if (mode.options.derivatives == DerivativeSource::kInput && !mode.options.localisation.surfaces) {
      ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
      EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-9);
    }
    ASSERT_EQ(out.limbs.size(), mode.options.limbs.size());
    for (const LimbOutput& limb : out.limbs) {
      for (std::size_t i = 0; i < limb.joints.size(); ++i) {
        EXPECT_EQ(limb.joint_torques[static_cast<Eigen::Index>(i)],
                  out.joint_torques[limb.joints[i]]);
      }
    }
  }
}

}  // namespace
}  // namespace wbe::core::test
