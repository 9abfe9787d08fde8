// The output record's place for optional keys (service/replay_output.hpp, AppendEstimate's
// `optional_keys`): verbatim after "contact_wrenches", before "health", nothing when empty.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "service/replay_output.hpp"
#include "wbe/core/estimator.hpp"

namespace wbe::service {
namespace {

TEST(ReplayOutput, OptionalKeysGoAfterContactWrenchesAndBeforeHealth) {
  core::ModelOptions model_options;
  model_options.sensors = std::vector<std::string>{"arm_ft"};
  const core::Model model = core::Model::FromUrdfFile(
      std::filesystem::path(WBE_TEST_DATA) / "two_sensor_arm.urdf", model_options);
  core::EstimatorOptions options;
  options.default_contact_frames = {"base", "tip"};
  core::Estimator estimator(model, options);
  core::EstimatorInput in = estimator.MakeInput();
  in.imu.proper_acceleration = core::Vec3(0.0, 0.0, 9.81);
  core::EstimatorOutput out = estimator.MakeOutput();
  (void)estimator.Estimate(in, &out);
  const EstimateWriter writer(model);

  std::string extra;
  EstimateWriter::AppendKey("located_contacts", &extra);
  extra += "[]";
  EstimateWriter::AppendKey("ft_offsets", &extra);
  extra += "{\"arm_ft\":[";
  EstimateWriter::AppendNumber(0.5, &extra);
  extra += "]}";
  EXPECT_EQ(extra, R"(,"located_contacts":[],"ft_offsets":{"arm_ft":[0.5]})");

  for (const bool unhealthy : {false, true}) {
    if (unhealthy) {
      out.sensor_health[0] = core::SensorHealth::kSaturated;
      out.submodel_valid[0] = false;
    }
    std::string plain;
    std::string with;
    const bool flagged = writer.AppendEstimate(1.0, out, &plain);
    EXPECT_EQ(writer.AppendEstimate(1.0, out, &with, extra), flagged);
    EXPECT_EQ(flagged, unhealthy);
    std::string expected = plain;
    const std::size_t health = plain.find(",\"health\":");
    expected.insert(health == std::string::npos ? plain.size() - 1 : health, extra);
    EXPECT_EQ(with, expected);
    EXPECT_LT(with.find("\"contact_wrenches\""), with.find("\"located_contacts\""));
  }
}

}  // namespace
}  // namespace wbe::service
