// The added cost of contact localisation per sample: one whole-body estimate on iCubGenova04
// (4 sensors, 5 contacts) with and without the locator on the four limbs, with nothing
// touching the robot, one forearm push, and pushes on all four limbs at once (the worst case:
// every sub-model's line is cast against its meshes).
//
//   build/<dir>/bench/wbe_bench_localisation --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/locator.hpp"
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

std::shared_ptr<const LinkSurfaces> Surfaces() {
  static const auto surfaces = std::make_shared<const LinkSurfaces>(
      LoadLinkSurfaces(Icub(), resolver::ResolveRobotModel("iCubGenova04")));
  return surfaces;
}

/// A 10 N push along the inward normal at the centroid of a triangle of `link`'s mesh, as a
/// wrench at the link frame in its coordinates.
ExternalWrench Push(const std::string& link, int triangle) {
  const Model& model = Icub();
  const FrameIndex f = model.FrameIndexOf(link);
  const LinkSurface& s =
      Surfaces()->links[static_cast<std::size_t>(Surfaces()->surface_of_frame[f])];
  const int t = triangle % s.triangles();
  const Vec3 p_body = (s.vertices[3 * t] + s.vertices[3 * t + 1] + s.vertices[3 * t + 2]) / 3.0;
  const Transform& X = model.frames()[static_cast<std::size_t>(f)].X_body_frame;
  const Vec3 p = X.Inverse().Apply(p_body);
  const Vec3 force = X.R.transpose() * (-10.0 * s.normals[static_cast<std::size_t>(t)]);
  Vec6 w;
  w << force, p.cross(force);
  return {f, w};
}

void Run(benchmark::State& state, bool locate, const std::vector<ExternalWrench>& pushes) {
  const Model& model = Icub();
  EstimatorOptions options;
  options.default_contact_frames = {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"};
  if (locate) {
    options.localisation.surfaces = Surfaces();
    for (const char* frame : {"l_forearm", "r_forearm", "l_lower_leg", "r_lower_leg"}) {
      options.localisation.sub_models.push_back(
          model.submodels()[static_cast<std::size_t>(model.SubModelOfFrame(model.FrameIndexOf(frame)))]
              .name);
    }
  }
  Estimator estimator(model, options);
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  in.q = VecX::Zero(model.nq());
  in.q[*model.FindJoint("l_elbow")] = 0.6;
  in.q[*model.FindJoint("r_elbow")] = 0.6;
  in.dq.setZero();
  in.ddq.setZero();
  in.imu = BaseMotion::Fixed(Vec3(0.0, 0.0, -9.81));
  Data data(model);
  VecX tau(model.nq());
  if (Rnea(model, &data, in.q, in.dq, in.ddq, in.imu, pushes, tau) != Status::kOk) {
    throw std::runtime_error("Rnea failed");
  }
  for (std::size_t i = 0; i < in.ft.size(); ++i) {
    (void)SensorWrench(model, data, static_cast<SensorIndex>(i), &in.ft[i]);
  }
  if (estimator.Estimate(in, &out) != Status::kOk) {
    state.SkipWithError("Estimate did not return kOk");
    return;
  }
  int located = 0;
  for (const LocatedContact& lc : out.located) {
    located += lc.status == LocationStatus::kLocated || lc.status == LocationStatus::kAmbiguous;
  }
  state.counters["located"] = located;
  for (auto _ : state) {
    in.t += 0.001;  // 1 kHz: the locator's smoothing averages the contact at rest
    const Status status = estimator.Estimate(in, &out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.external_joint_torques.data());
    benchmark::ClobberMemory();
  }
}

void BM_Estimate_NoLocator_Quiet(benchmark::State& s) { Run(s, false, {}); }
void BM_Estimate_Locator_Quiet(benchmark::State& s) { Run(s, true, {}); }
void BM_Estimate_NoLocator_ForearmPush(benchmark::State& s) {
  Run(s, false, {Push("l_forearm", 100)});
}
void BM_Estimate_Locator_ForearmPush(benchmark::State& s) {
  Run(s, true, {Push("l_forearm", 100)});
}
void BM_Estimate_NoLocator_FourLimbPushes(benchmark::State& s) {
  Run(s, false, {Push("l_forearm", 100), Push("r_forearm", 200), Push("l_lower_leg", 300),
                 Push("r_lower_leg", 400)});
}
void BM_Estimate_Locator_FourLimbPushes(benchmark::State& s) {
  Run(s, true, {Push("l_forearm", 100), Push("r_forearm", 200), Push("l_lower_leg", 300),
                Push("r_lower_leg", 400)});
}

BENCHMARK(BM_Estimate_NoLocator_Quiet);
BENCHMARK(BM_Estimate_Locator_Quiet);
BENCHMARK(BM_Estimate_NoLocator_ForearmPush);
BENCHMARK(BM_Estimate_Locator_ForearmPush);
BENCHMARK(BM_Estimate_NoLocator_FourLimbPushes);
BENCHMARK(BM_Estimate_Locator_FourLimbPushes);

}  // namespace
}  // namespace wbe::core

BENCHMARK_MAIN();
