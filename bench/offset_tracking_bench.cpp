// The cost of online offset tracking on iCubGenova04 (4 sensors, 5 contacts, hanging, limbs
// moving): OffsetTracker::Update alone (the goal: <= 2 us for four sensors), and one
// EstimationCycle::Run with and without it.
//
//   build/<dir>/bench/wbe_bench_offset_tracking --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "wbe/core/cycle.hpp"
#include "wbe/core/dynamics.hpp"
#include "wbe/core/offset_tracking.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::core {
namespace {

const Model& Icub() {
  static const Model model = [] {
    ModelOptions options;
    options.sensors = std::vector<std::string>{"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"};
    return Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04"), options);
  }();
  return model;
}

/// A cycle fed one consistent, contact-free moving sample (readings from the core RNEA).
EstimationCycle MakeCycle(bool tracking) {
  const Model& model = Icub();
  EstimatorOptions options;
  options.default_contact_frames = {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"};
  EstimationCycle cycle(model, options);
  if (tracking) {
    OffsetTrackingOptions o;
    o.enabled = true;
    cycle.EnableOffsetTracking(o, /*trusted=*/true);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = model.nq();
  const VecX q = VecX::NullaryExpr(n, [&] { return 0.5 * u(rng); });
  const VecX dq = VecX::NullaryExpr(n, [&] { return u(rng); });
  const VecX ddq = VecX::NullaryExpr(n, [&] { return 2.0 * u(rng); });
  const BaseMotion base = BaseMotion::Fixed(Vec3(0.0, 0.0, -9.81));
  Data data(model);
  VecX tau(n);
  (void)Rnea(model, &data, q, dq, ddq, base, {}, tau);
  cycle.inputs().PushImu(0.0, base.proper_acceleration, base.angular_velocity,
                         &base.angular_acceleration);
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    Vec6 y;
    (void)SensorWrench(model, data, static_cast<SensorIndex>(s), &y);
    cycle.inputs().PushFt(static_cast<SensorIndex>(s), 0.0, y);
  }
  cycle.joint_input().q = q;
  cycle.joint_input().dq = dq;
  cycle.joint_input().ddq = ddq;
  return cycle;
}

void BM_OffsetTrackerUpdate_4Sensors(benchmark::State& state) {
  EstimationCycle cycle = MakeCycle(true);
  (void)cycle.Run(0.0, true);
  OffsetTracker& tracker = *cycle.offset_tracker();
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-9;  // stays within stale_after; the innovation is that of the sample above
    tracker.Update(t, &cycle.estimator());
    benchmark::DoNotOptimize(tracker.sensors().data());
  }
}

void BM_Cycle_4Sensors(benchmark::State& state) {
  EstimationCycle cycle = MakeCycle(state.range(0) != 0);
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-9;
    benchmark::DoNotOptimize(cycle.Run(t, true));
  }
  state.SetLabel(state.range(0) != 0 ? "with tracking" : "without tracking");
}

BENCHMARK(BM_OffsetTrackerUpdate_4Sensors);
BENCHMARK(BM_Cycle_4Sensors)->Arg(0)->Arg(1);

}  // namespace
}  // namespace wbe::core

BENCHMARK_MAIN();
