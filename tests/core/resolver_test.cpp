/// Robot model resolution (resolver.hpp): the names the tests rely on resolve, paths pass
/// through, and an unknown robot's error says where it looked.

#include "wbe/core/resolver.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace wbe::core {
namespace {

TEST(Resolver, RobotNameFindsTheInstalledModel) {
  const std::filesystem::path urdf = ResolveRobotModel("iCubGenova04");
  EXPECT_TRUE(std::filesystem::is_regular_file(urdf)) << urdf;
  EXPECT_EQ(urdf.filename(), "model.urdf");
  EXPECT_EQ(urdf.parent_path().filename(), "iCubGenova04");
}

TEST(Resolver, PathPassesThrough) {
  const std::filesystem::path fixture = test::FixturePath("sensor_arm.urdf");
  EXPECT_TRUE(std::filesystem::equivalent(ResolveRobotModel(fixture.string()), fixture));
}

TEST(Resolver, UnknownRobotListsEveryPlaceSearched) {
  std::string msg;
  try {
    (void)ResolveRobotModel("iCubNowhere99");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  EXPECT_CONTAINS(msg, "iCubNowhere99");
  const std::vector<std::filesystem::path> dirs = RobotSearchDirectories();
  EXPECT_FALSE(dirs.empty());
  for (const auto& dir : dirs) {
    EXPECT_CONTAINS(msg, dir.string());
  }
  EXPECT_CONTAINS(msg, "icub-models");  // how to install them
}

TEST(Resolver, MissingPathIsAnError) {
  EXPECT_THROW((void)ResolveRobotModel("/nonexistent/dir/model.urdf"), std::runtime_error);
}

}  // namespace
}  // namespace wbe::core
