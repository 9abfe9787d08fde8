// One whole-body estimator sample on iCubGenova04: kinematics, every sub-model's balance,
// tau_e and joint torques. The core RNEA of the same model runs in the same process for scale.
//
//   build/<dir>/bench/wbe_bench_estimator --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/resolver/resolver.hpp"
#include "icub_limbs.hpp"

namespace wbe::core {
namespace {

const Model& Icub(bool six_sensors) {
  static const Model four = [] {
    ModelOptions options;
    options.sensors = std::vector<std::string>{"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"};
    return Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04"), options);
  }();
  static const Model six = Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04"));
  return six_sensors ? six : four;
}

/// A random moving state with F/T readings consistent with random contact wrenches.
struct Sample {
  VecX q, dq, ddq;
  BaseMotion base;
  std::vector<Vec6> readings;
};

Sample MakeSample(const Model& model, const std::vector<std::string>& contact_frames) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = model.nq();
  Sample s;
  s.q = VecX::NullaryExpr(n, [&] { return 0.5 * u(rng); });
  s.dq = VecX::NullaryExpr(n, [&] { return u(rng); });
  s.ddq = VecX::NullaryExpr(n, [&] { return 2.0 * u(rng); });
  s.base = {Vec3(0.3, -0.2, 9.9), Vec3(0.1, 0.2, -0.1), Vec3(0.5, -0.3, 0.2)};
  std::vector<ExternalWrench> external;
  for (std::size_t i = 1; i < contact_frames.size(); ++i) {  // [0] is the base link
    external.push_back({model.FrameIndexOf(contact_frames[i]),
                        Vec6::NullaryExpr([&] { return 20.0 * u(rng); })});
  }
  Data data(model);
  VecX tau(n);
  if (Rnea(model, &data, s.q, s.dq, s.ddq, s.base, external, tau) != Status::kOk) {
    throw std::runtime_error("Rnea failed");
  }
  s.readings.resize(model.sensors().size());
  for (std::size_t i = 0; i < s.readings.size(); ++i) {
    (void)SensorWrench(model, data, static_cast<SensorIndex>(i), &s.readings[i]);
  }
  return s;
}

void RunEstimator(benchmark::State& state, bool six_sensors, const std::string& imu_frame,
                  bool multi_contact, bool limbs = false) {
  const Model& model = Icub(six_sensors);
  std::vector<std::string> frames = {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"};
  if (six_sensors) {
    frames.insert(frames.begin() + 3, {"l_lower_leg", "r_lower_leg"});
  }
  EstimatorOptions options;
  if (multi_contact) {
    for (const std::string& f : frames) {
      if (f != "l_hand") {
        options.contacts.push_back({model.FrameIndexOf(f), ContactKind::kWrench, Vec3::UnitZ()});
      }
    }
    options.contacts.push_back({model.FrameIndexOf("l_hand"), ContactKind::kForce, Vec3::UnitZ()});
    options.contacts.push_back({model.FrameIndexOf("l_forearm"), ContactKind::kForceDirection,
                                Vec3(0.3, -0.5, 0.8).normalized()});
  } else {
    options.default_contact_frames = frames;
  }
  if (!imu_frame.empty()) {
    options.imu_frame = model.FrameIndexOf(imu_frame);
  }
  if (limbs) {
    options.limbs = wbe::test::IcubLimbs();  // config/icub.yaml's
  }
  Estimator estimator(model, options);
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  const Sample s = MakeSample(model, frames);
  in.q = s.q;
  in.dq = s.dq;
  in.ddq = s.ddq;
  in.imu = s.base;  // (for a non-base IMU frame this is just some reading)
  in.ft = s.readings;
  if (estimator.Estimate(in, &out) != Status::kOk) {
    state.SkipWithError("Estimate did not return kOk");
    return;
  }
  for (auto _ : state) {
    const Status status = estimator.Estimate(in, &out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.joint_torques.data());
    benchmark::ClobberMemory();
  }
}

void BM_Estimate_4Sensors_5Contacts(benchmark::State& state) {
  RunEstimator(state, false, "", false);
}
void BM_Estimate_4Sensors_5Contacts_SixLimbs(benchmark::State& state) {
  RunEstimator(state, false, "", false, true);
}
void BM_Estimate_6Sensors_7Contacts(benchmark::State& state) {
  RunEstimator(state, true, "", false);
}
void BM_Estimate_4Sensors_HeadImu(benchmark::State& state) {
  RunEstimator(state, false, "head_imu_0", false);
}
void BM_Estimate_4Sensors_ForceAndDirectedForceOnLeftArm(benchmark::State& state) {
  RunEstimator(state, false, "", true);
}

void BM_CoreRnea(benchmark::State& state) {
  const Model& model = Icub(false);
  const Sample s = MakeSample(model, {"root_link"});
  Data data(model);
  VecX tau(model.nq());
  for (auto _ : state) {
    const Status status = Rnea(model, &data, s.q, s.dq, s.ddq, s.base, {}, tau);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_CoreRnea);
BENCHMARK(BM_Estimate_4Sensors_5Contacts);
BENCHMARK(BM_Estimate_4Sensors_5Contacts_SixLimbs);
BENCHMARK(BM_Estimate_6Sensors_7Contacts);
BENCHMARK(BM_Estimate_4Sensors_HeadImu);
BENCHMARK(BM_Estimate_4Sensors_ForceAndDirectedForceOnLeftArm);

}  // namespace
}  // namespace wbe::core

BENCHMARK_MAIN();
