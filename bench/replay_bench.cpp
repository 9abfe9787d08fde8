// The per-line costs of `wbe replay` on iCubGenova04 (4 sensors, 5 contacts): parsing one
// 4.3 KB input line with the simdjson reader and with the hand-written reference reader
// (WBE_REPLAY_JSON=reference), formatting one output record, and the estimate between them,
// in one run. The whole program's samples/s: bench/run_replay_bench.sh.
//
//   build/<dir>/bench/wbe_bench_replay --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "service/replay_input.hpp"
#include "service/replay_output.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::service {
namespace {

const core::Model& Icub() {
  static const core::Model model = [] {
    core::ModelOptions options;
    options.sensors = std::vector<std::string>{"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"};
    return core::Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04"), options);
  }();
  return model;
}

core::Estimator& IcubEstimator() {
  static core::Estimator estimator = [] {
    core::EstimatorOptions options;
    options.default_contact_frames = {"root_link", "l_hand", "r_hand", "l_sole", "r_sole"};
    return core::Estimator(Icub(), options);
  }();
  return estimator;
}

/// A full-precision input line like replay_generate's (random values, every key of the spec).
std::string InputLine() {
  const core::Model& model = Icub();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::string line = "{\"t\":";
  EstimateWriter::AppendNumber(12.345, &line);
  for (const char* map : {"q", "dq", "ddq"}) {
    line += std::string(",\"") + map + "\":{";
    for (int j = 0; j < model.nq(); ++j) {
      line += j > 0 ? "," : "";
      EstimateWriter::AppendString(model.joints()[static_cast<std::size_t>(j)].name, &line);
      line += ':';
      EstimateWriter::AppendNumber(u(rng), &line);
    }
    line += '}';
  }
  line += ",\"base\":{";
  const char* fields[] = {"proper_acceleration", "angular_velocity", "angular_acceleration"};
  for (int f = 0; f < 3; ++f) {
    line += std::string(f > 0 ? "," : "") + "\"" + fields[f] + "\":[";
    for (int i = 0; i < 3; ++i) {
      line += i > 0 ? "," : "";
      EstimateWriter::AppendNumber(f == 0 && i == 2 ? 9.81 + u(rng) : u(rng), &line);
    }
    line += ']';
  }
  line += "},\"ft\":{";
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    line += s > 0 ? "," : "";
    EstimateWriter::AppendString(model.sensors()[s].name, &line);
    line += ":[";
    for (int i = 0; i < 6; ++i) {
      line += i > 0 ? "," : "";
      EstimateWriter::AppendNumber(30.0 * u(rng), &line);
    }
    line += ']';
  }
  line += "}}";
  return line;
}

void ParseLine(benchmark::State& state, bool reference) {
  if (reference) {
    setenv("WBE_REPLAY_JSON", "reference", 1);
  } else {
    unsetenv("WBE_REPLAY_JSON");
  }
  ReplayLineParser parser(IcubEstimator());  // reads WBE_REPLAY_JSON here
  unsetenv("WBE_REPLAY_JSON");
  ReplaySample sample = MakeReplaySample(IcubEstimator());
  const std::string line = InputLine();
  if (!parser.Parse(line, &sample)) {
    state.SkipWithError(sample.error.c_str());
    return;
  }
  for (auto _ : state) {
    const bool ok = parser.Parse(line, &sample);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(sample.input.q.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * line.size()));
  state.counters["line_bytes"] = static_cast<double>(line.size());
}

void BM_ParseLine_Simdjson(benchmark::State& state) { ParseLine(state, false); }
void BM_ParseLine_Reference(benchmark::State& state) { ParseLine(state, true); }

/// The estimate of the parsed line, and its output record.
struct Estimated {
  core::EstimatorOutput out;
  double t = 0.0;
};

Estimated EstimateLine() {
  core::Estimator& estimator = IcubEstimator();
  ReplayLineParser parser(estimator);
  ReplaySample sample = MakeReplaySample(estimator);
  (void)parser.Parse(InputLine(), &sample);
  Estimated e{estimator.MakeOutput(), sample.input.t};
  (void)estimator.Estimate(sample.input, &e.out);
  return e;
}

void BM_Estimate(benchmark::State& state) {
  core::Estimator& estimator = IcubEstimator();
  ReplayLineParser parser(estimator);
  ReplaySample sample = MakeReplaySample(estimator);
  (void)parser.Parse(InputLine(), &sample);
  core::EstimatorOutput out = estimator.MakeOutput();
  for (auto _ : state) {
    const core::Status status = estimator.Estimate(sample.input, &out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.joint_torques.data());
    benchmark::ClobberMemory();
  }
}

void BM_FormatEstimate(benchmark::State& state) {
  const Estimated e = EstimateLine();
  const EstimateWriter writer(Icub());
  std::string text;
  for (auto _ : state) {
    text.clear();
    const bool flagged = writer.AppendEstimate(e.t, e.out, &text);
    benchmark::DoNotOptimize(flagged);
    benchmark::DoNotOptimize(text.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
  state.counters["record_bytes"] = static_cast<double>(text.size());
}

BENCHMARK(BM_ParseLine_Simdjson);
BENCHMARK(BM_ParseLine_Reference);
BENCHMARK(BM_Estimate);
BENCHMARK(BM_FormatEstimate);

}  // namespace
}  // namespace wbe::service

BENCHMARK_MAIN();
