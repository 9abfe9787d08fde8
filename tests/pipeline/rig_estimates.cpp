// The in-process rig's front end over a scenario: the plant steps, EstimateFromPlant (the
// experiment rig's path into core::EstimationCycle) estimates each sample, and every estimate
// is written as `wbe replay` writes it. front_ends_test.py compares this with `wbe replay` and
// with `wbe serve` over DDS.
//
// usage: pipeline_rig_estimates SCENARIO CONFIG OUT.jsonl [DURATION]

#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include "service/config.hpp"
#include "service/plant_estimation.hpp"
#include "service/replay_output.hpp"
#include "service/sim_setup.hpp"
#include "wbe/core/cycle.hpp"
#include "wbe/sim/simulation.hpp"

int main(int argc, char** argv) {
  using namespace wbe;
  if (argc < 4 || argc > 5) {
    std::cerr << "usage: " << argv[0] << " SCENARIO CONFIG OUT.jsonl [DURATION]\n";
    return 2;
  }
  try {
    const std::string scenario = argv[1];
    const double duration = argc == 5 ? std::strtod(argv[4], nullptr) : 0.0;
    const service::SimSetup setup = service::LoadSimSetup(scenario, "", "", duration);
    const service::Config config = service::LoadConfig(argv[2]);
    const core::Model model = core::Model::FromUrdfFile(service::ResolveModelPath(config),
                                                        service::MakeModelOptions(config));
    service::ValidateAgainstModel(config, model);
    core::EstimatorOptions options = service::MakeEstimatorOptions(config, model);
    options.imu_frame = core::kNone;  // the plant's base motion, as a replay line's `base`
    core::EstimationCycle cycle(model, options);
    const std::vector<int> plant_sensor = service::PlantSensorMap(setup.model, model);
    sim::Simulation simulation(setup.model, setup.scenario,
                               setup.actuators ? &*setup.actuators : nullptr);
    const service::EstimateWriter writer(model);
    std::ofstream out(argv[3], std::ios::binary);
    std::string text;
    while (!simulation.done()) {
      service::StepOrThrow(simulation, scenario);
      const sim::SimSample& s = simulation.sample();
      const core::Status status = service::EstimateFromPlant(s, plant_sensor, &cycle);
      text.clear();
      if (status == core::Status::kOk) {
        (void)writer.AppendEstimate(s.t, cycle.output(), &text);
      } else {
        service::EstimateWriter::AppendError(true, s.t, core::ToString(status), &text);
      }
      out << text << '\n';
    }
    out.flush();
    if (!out) {
      std::cerr << argv[3] << ": write failed\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "pipeline_rig_estimates: error: " << e.what() << '\n';
    return 2;
  }
  return 0;
}
