// wbe_bench_control: the cost of one control cycle (core/control.hpp) on iCubGenova04's right
// arm: LimbController::Update with the 2 Hz low-pass, and the gravity feed-forward g(q).

#include <benchmark/benchmark.h>

#include <memory>

#include "wbe/core/control.hpp"
#include "wbe/resolver/resolver.hpp"

namespace {

using namespace wbe::core;

const Model& Icub() {
  static const std::unique_ptr<Model> model =
      std::make_unique<Model>(Model::FromUrdfFile(wbe::resolver::ResolveRobotModel("iCubGenova04")));
  return *model;
}

LimbControlParams RightArm() {
  LimbControlParams p;
  p.name = "right_arm";
  p.joints = {"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"};
  p.T = MatX::Identity(4, 4);
  p.T.topLeftCorner(3, 3) = ShoulderCouplingMatrix(0.6154);
  p.kp = 100.0 * p.T * p.T.transpose();
  p.volts_per_newton_metre = VecX::Constant(4, 0.3);
  p.voltage_limit = VecX::Constant(4, 12.0);
  p.lowpass_hz = 2.0;
  return p;
}

void BM_LimbControllerUpdate(benchmark::State& state) {
  const Model& model = Icub();
  LimbController c(model, RightArm());
  const std::vector<double> kd(4, 0.6), qd = {-0.52, 0.65, 0.1, 1.27};
  (void)c.SetImpedance(kd, qd);
  VecX q = VecX::Zero(model.nq()), tau = VecX::Constant(model.nq(), 0.01), ff = q, u(4);
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.Update(q, tau, ff, u));
    benchmark::DoNotOptimize(u.data());
  }
}
BENCHMARK(BM_LimbControllerUpdate);

void BM_GravityCompensation(benchmark::State& state) {
  const Model& model = Icub();
  GravityCompensation g(model, Vec3(0, 0, -9.81));
  VecX q = VecX::Zero(model.nq()), tau(model.nq());
  for (auto _ : state) {
    benchmark::DoNotOptimize(g.Compute(q, tau));
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_GravityCompensation);

void BM_LowPassStep(benchmark::State& state) {
  FirstOrderLowPass f(2.0, 1.0, 0.001);
  double x = 1.0;
  for (auto _ : state) {
    x = f.Step(x) + 1e-9;
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_LowPassStep);

}  // namespace

BENCHMARK_MAIN();
