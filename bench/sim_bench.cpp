/// Google Benchmark: simulated steps per second of the Bullet iCub plant at a 1 ms step, one
/// thread (items_per_second = steps/s; real time is 1000 steps/s). Cases:
///  * PlantFixedTorques: fixed base, joint torques only (the plant alone, no actuator model);
///  * FixedBaseActuators: the static_pose scenario: fixed base, 32 geared elastic actuators
///    with the PD in voltage, sensors and truth (Simulation::Step, no logging);
///  * StandingActuators: the standing scenario: floating base on the ground, both soles in
///    contact, actuators, sensors and truth.
/// The scenario cases take `hulls`: 1 = the URDF's mesh colliders (convex hulls of the 39 STL
/// meshes, the default), 0 = none (standing then uses the two fitted sole boxes).
/// The logging of `wbe sim` (JSON) is not included.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"
#include "wbe/sim/plant.hpp"
#include "wbe/sim/simulation.hpp"

namespace {

using wbe::core::Model;
using wbe::core::VecX;

const Model& Icub() {
  static const auto model =
      std::make_unique<Model>(Model::FromUrdfFile(wbe::resolver::ResolveRobotModel("iCubGenova04")));
  return *model;
}

std::filesystem::path Source(const char* relative) {
  return std::filesystem::path(WBE_SOURCE_DIR) / relative;
}

void PlantFixedTorques(benchmark::State& state) {
  const Model& model = Icub();
  wbe::sim::PlantOptions options;
  options.joint_limits = state.range(0) != 0;
  wbe::sim::Plant plant(model, options);
  VecX q = VecX::Zero(model.nq());
  q[model.JointIndexOf("l_elbow")] = 0.9;
  q[model.JointIndexOf("r_elbow")] = 0.9;
  plant.SetState(q, VecX::Zero(model.nq()), wbe::core::Transform::Identity());
  const VecX tau = VecX::Constant(model.nq(), 0.01);
  for (auto _ : state) {
    (void)plant.SetJointTorques(tau);
    benchmark::DoNotOptimize(plant.Step());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(PlantFixedTorques)->Arg(0)->Arg(1)->ArgName("limits")->Unit(benchmark::kMicrosecond);

void RunScenario(benchmark::State& state, const char* file) {
  const Model& model = Icub();
  wbe::sim::Scenario scenario = wbe::sim::LoadScenario(Source(file));
  scenario.duration = 1e6;
  scenario.link_colliders = state.range(0) != 0;
  const auto actuators = wbe::sim::LoadActuatorConfig(scenario.actuators, model);
  wbe::sim::Simulation simulation(model, scenario, &actuators);
  for (int n = 0; n < 200; ++n) {  // settle the contacts first
    (void)simulation.Step();
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(simulation.Step());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["contact_points"] = simulation.truth().contact_points;
}

void FixedBaseActuators(benchmark::State& state) {
  RunScenario(state, "config/scenarios/static_pose.yaml");
}
BENCHMARK(FixedBaseActuators)->Arg(1)->Arg(0)->ArgName("hulls")->Unit(benchmark::kMicrosecond);

void StandingActuators(benchmark::State& state) {
  RunScenario(state, "config/scenarios/standing.yaml");
}
BENCHMARK(StandingActuators)->Arg(1)->Arg(0)->ArgName("hulls")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
