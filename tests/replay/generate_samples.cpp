/// replay_generate: writes a synthetic, physically consistent `wbe replay` input (and, with
/// --truth, the output the estimator should give), made with the core model only. Used for
/// the replay throughput and memory measurements in docs/replay.md.
///
///   replay_generate --samples 100000 --output samples.jsonl [--truth truth.jsonl]
///                   [--model iCubGenova04] [--sensors l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft]
///                   [--contacts root_link,l_hand,r_hand,l_sole,r_sole] [--seed 1]

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <sstream>

#include "synthetic.hpp"
#include "wbe/resolver/resolver.hpp"

namespace {

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    if (!item.empty()) {
      out.push_back(item);
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Synthetic `wbe replay` input with known answers", "replay_generate"};
  std::string model_name = "iCubGenova04";
  std::string sensors = "l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft";
  std::string contacts = "root_link,l_hand,r_hand,l_sole,r_sole";
  std::string output = "-";
  std::string truth;
  long samples = 1000;
  std::uint64_t seed = 1;
  double dt = 0.001;
  app.add_option("--model", model_name, "Robot name or URDF path")->capture_default_str();
  app.add_option("--sensors", sensors, "Comma-separated F/T sensors")->capture_default_str();
  app.add_option("--contacts", contacts, "Comma-separated contacts, one per sub-model")
      ->capture_default_str();
  app.add_option("--samples", samples, "Number of lines")->capture_default_str();
  app.add_option("--seed", seed, "Random seed")->capture_default_str();
  app.add_option("--dt", dt, "Time step [s]")->capture_default_str();
  app.add_option("--output", output, "Input file to write; - is stdout")->capture_default_str();
  app.add_option("--truth", truth, "Also write the expected replay output here");
  CLI11_PARSE(app, argc, argv);

  try {
    wbe::core::ModelOptions options;
    options.sensors = Split(sensors);
    const wbe::core::Model model =
        wbe::core::Model::FromUrdfFile(wbe::resolver::ResolveRobotModel(model_name), options);
    wbe::replay_test::SyntheticGenerator generator(model, Split(contacts), seed);
    std::ofstream file;
    std::ostream* out = &std::cout;
    if (output != "-") {
      file.open(output);
      out = &file;
    }
    std::ofstream truth_file;
    if (!truth.empty()) {
      truth_file.open(truth);
    }
    for (long i = 0; i < samples; ++i) {
      const wbe::replay_test::SyntheticSample s =
          generator.Next(static_cast<double>(i) * dt);
      *out << generator.InputLine(s) << '\n';
      if (truth_file.is_open()) {
        truth_file << generator.TruthLine(s) << '\n';
      }
    }
    if (!*out || (truth_file.is_open() && !truth_file)) {
      std::cerr << "replay_generate: write error\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "replay_generate: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
