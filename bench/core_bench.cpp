/// Google Benchmark timings of wbe's core dynamics on iCubGenova04 with a floating base.
///
/// Two models:
///  * NoSensors: no F/T sensor selected, so every fixed joint is merged: 33 bodies (the base and
///    32 moving joints), the same tree Pinocchio builds (bench/pinocchio_bench.cpp).
///  * FourSensors: the four proximal F/T sensors (arms and legs) kept as cuts: 37 bodies, the model
///    the estimator uses.
///
/// Inputs are random but fixed (bench_inputs.hpp, drawn per joint name) and identical to the
/// Pinocchio benchmark's. Every iteration repeats the same call on the same inputs; the results
/// go through benchmark::DoNotOptimize and ClobberMemory so that the call cannot be elided.
///
/// `--dump_reference=fixed|floating` prints wbe's results on those inputs instead (for
/// wbe_bench_pinocchio's cross-check; see wbe_reference.hpp).

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bench_inputs.hpp"
#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"
#include "wbe_reference.hpp"

namespace {

using wbe::core::BaseMotion;
using wbe::core::Data;
using wbe::core::FrameIndex;
using wbe::core::Model;
using wbe::core::ModelOptions;
using wbe::core::Status;
using wbe::core::VecX;

/// A model with its inputs, built once per process.
struct Setup {
  Model model;
  VecX q, dq, ddq;
  BaseMotion base;
  FrameIndex frame = wbe::core::kNone;
};

Setup MakeSetup(const ModelOptions& options) {
  const std::filesystem::path urdf = wbe::resolver::ResolveRobotModel(wbe::bench::kRobot);
  Setup s{
      Model::FromUrdfFile(urdf, options), VecX(), VecX(), VecX(), BaseMotion(), wbe::core::kNone};
  const int nq = s.model.nq();
  std::vector<wbe::bench::JointRange> ranges;
  for (const wbe::core::Joint& joint : s.model.joints()) {
    ranges.push_back({joint.name, joint.has_position_limits ? joint.lower : 0.0,
                      joint.has_position_limits ? joint.upper : 0.0});
  }
  const auto inputs = wbe::bench::MakeJointInputs(ranges);
  s.q.resize(nq);
  s.dq.resize(nq);
  s.ddq.resize(nq);
  for (int j = 0; j < nq; ++j) {
    const wbe::bench::JointInput& in = inputs.at(s.model.joints()[j].name);
    s.q[j] = in.q;
    s.dq[j] = in.dq;
    s.ddq[j] = in.ddq;
  }
  const wbe::bench::BaseInput base = wbe::bench::MakeBaseInput();
  const auto proper = base.ProperAcceleration();
  s.base.proper_acceleration = wbe::core::Vec3(proper[0], proper[1], proper[2]);
  s.base.angular_velocity =
      wbe::core::Vec3(base.angular_velocity[0], base.angular_velocity[1], base.angular_velocity[2]);
  s.base.angular_acceleration = wbe::core::Vec3(
      base.angular_acceleration[0], base.angular_acceleration[1], base.angular_acceleration[2]);
  s.frame = s.model.FrameIndexOf(wbe::bench::kJacobianFrame);
  return s;
}

const Setup& NoSensors() {
  static const Setup setup = [] {
    ModelOptions options;
    options.sensors = std::vector<std::string>{};
    return MakeSetup(options);
  }();
  return setup;
}

const Setup& FourSensors() {
  static const Setup setup = [] {
    ModelOptions options;
    options.sensors = std::vector<std::string>{"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"};
    return MakeSetup(options);
  }();
  return setup;
}

using SetupFn = const Setup& (*)();

/// Runs `call` once outside the timed loop and marks the benchmark failed unless it returns kOk.
template <typename Call>
bool FirstCallOk(benchmark::State& state, Call&& call) {
  const Status status = call();
  if (status != Status::kOk) {
    state.SkipWithError(("call returned " + std::string(wbe::core::ToString(status))).c_str());
    return false;
  }
  return true;
}

/// The timed loop every benchmark here shares: `call` once untimed (the benchmark fails unless
/// it returns kOk), then repeated, with its status and `result` (the buffer it writes) kept
/// observable so that the call cannot be elided.
template <typename Call>
void TimeCall(benchmark::State& state, Call&& call, const double* result) {
  if (!FirstCallOk(state, call)) {
    return;
  }
  for (auto _ : state) {
    Status status = call();
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(result);
    benchmark::ClobberMemory();
  }
}

void BM_Rnea(benchmark::State& state, SetupFn setup_fn) {
  const Setup& s = setup_fn();
  Data data(s.model);
  VecX tau = VecX::Zero(s.model.nq());
  TimeCall(
      state, [&] { return wbe::core::Rnea(s.model, &data, s.q, s.dq, s.ddq, s.base, {}, tau); },
      tau.data());
  state.counters["bodies"] = s.model.nbodies();
}

void BM_ForwardKinematics(benchmark::State& state, SetupFn setup_fn) {
  const Setup& s = setup_fn();
  Data data(s.model);
  TimeCall(
      state,
      [&] { return wbe::core::ForwardKinematics(s.model, &data, s.q, s.dq, s.ddq, s.base); },
      data.A.back().data());
  state.counters["bodies"] = s.model.nbodies();
}

void BM_ForwardKinematicsPositions(benchmark::State& state, SetupFn setup_fn) {
  const Setup& s = setup_fn();
  Data data(s.model);
  TimeCall(
      state, [&] { return wbe::core::ForwardKinematics(s.model, &data, s.q); },
      data.X_base_body.back().p.data());
  state.counters["bodies"] = s.model.nbodies();
}

/// The Jacobian alone, on kinematics computed once before the loop.
void BM_FrameJacobian(benchmark::State& state, SetupFn setup_fn) {
  const Setup& s = setup_fn();
  Data data(s.model);
  wbe::core::Mat6X J = wbe::core::Mat6X::Zero(6, s.model.nq());
  if (!FirstCallOk(state, [&] { return wbe::core::ForwardKinematics(s.model, &data, s.q); })) {
    return;
  }
  TimeCall(
      state,
      [&] {
        return wbe::core::FrameJacobian(s.model, data, s.frame, wbe::core::JacobianFrame::kLocal,
                                        J);
      },
      J.data());
}

/// Position kinematics of the whole tree, then the Jacobian: the work Pinocchio's
/// computeFrameJacobian(q) does (it updates only the frame's supporting joints).
void BM_FkPositionsAndFrameJacobian(benchmark::State& state, SetupFn setup_fn) {
  const Setup& s = setup_fn();
  Data data(s.model);
  wbe::core::Mat6X J = wbe::core::Mat6X::Zero(6, s.model.nq());
  auto call = [&] {
    const Status status = wbe::core::ForwardKinematics(s.model, &data, s.q);
    if (status != Status::kOk) {
      return status;
    }
    return wbe::core::FrameJacobian(s.model, data, s.frame, wbe::core::JacobianFrame::kLocal, J);
  };
  TimeCall(state, call, J.data());
}

/// Full (6 + nq) square mass matrix, both triangles.
void BM_Crba(benchmark::State& state, SetupFn setup_fn) {
  const Setup& s = setup_fn();
  Data data(s.model);
  wbe::core::MatX M = wbe::core::MatX::Zero(6 + s.model.nq(), 6 + s.model.nq());
  TimeCall(state, [&] { return wbe::core::Crba(s.model, &data, s.q, M); }, M.data());
}

using BenchmarkFn = void (*)(benchmark::State&, SetupFn);
constexpr std::pair<std::string_view, BenchmarkFn> kBenchmarks[] = {
    {"Rnea", BM_Rnea},
    {"ForwardKinematics", BM_ForwardKinematics},
    {"ForwardKinematicsPositions", BM_ForwardKinematicsPositions},
    {"FrameJacobian", BM_FrameJacobian},
    {"FkPositionsAndFrameJacobian", BM_FkPositionsAndFrameJacobian},
    {"Crba", BM_Crba},
};

void RegisterAll() {
  struct Variant {
    const char* name;
    SetupFn fn;
  };
  for (const Variant& v :
       {Variant{"NoSensors", &NoSensors}, Variant{"FourSensors", &FourSensors}}) {
    for (const auto& [name, fn] : kBenchmarks) {
      benchmark::RegisterBenchmark(("Wbe/" + std::string(name) + "/" + v.name).c_str(), fn, v.fn);
    }
  }
}

/// `--dump_reference=fixed|floating`: print wbe's results for the Pinocchio cross-check and exit.
int DumpReference(const std::string& which) {
  if (which != "fixed" && which != "floating") {
    std::fprintf(stderr, "error: --dump_reference takes 'fixed' or 'floating', got '%s'\n",
                 which.c_str());
    return 1;
  }
  const std::filesystem::path urdf = wbe::resolver::ResolveRobotModel(wbe::bench::kRobot);
  std::ostringstream text;
  wbe::bench::WriteReference(text,
                             wbe::bench::ComputeWbeReference(urdf.string(), which == "floating"));
  std::fputs(text.str().c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  constexpr std::string_view kDump = "--dump_reference=";
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with(kDump)) {
      try {
        return DumpReference(std::string(arg.substr(kDump.size())));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
      }
    }
  }
  try {
    const Setup& s = NoSensors();
    const Setup& s4 = FourSensors();
    std::printf("wbe on %s (%s): NoSensors %d bodies, FourSensors %d bodies, nq %d, frame %s\n",
                wbe::bench::kRobot, s.model.source().c_str(), s.model.nbodies(), s4.model.nbodies(),
                s.model.nq(), wbe::bench::kJacobianFrame);
    std::fflush(stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
