/// Robot model resolution (wbe/resolver/resolver.hpp): paths pass through, names follow the
/// documented search order, and an unknown robot's error says where it looked and how to install.

#include "wbe/resolver/resolver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "test_util.hpp"

namespace wbe::resolver {
namespace {

namespace fs = std::filesystem;
using service::testing::ScopedEnv;
using service::testing::TempDir;

const fs::path kProjectRobots = fs::path(WBE_SOURCE_DIR) / ".deps/icub-models/share/iCub/robots";

/// The message of the std::runtime_error that `fn` throws; fails the test if it does not throw.
template <typename Fn>
std::string ErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  ADD_FAILURE() << "expected std::runtime_error";
  return {};
}

/// A minimal file at <dir>/<robot>/model.urdf (the resolver only looks for the file).
fs::path AddRobot(const TempDir& dir, const std::string& robot) {
  return dir.Write(fs::path(robot) / "model.urdf", "<robot name=\"" + robot + "\"/>\n");
}

class ResolverTest : public ::testing::Test {
 protected:
  // Keep the caller's environment out of the search order.
  ScopedEnv robots_path_{"WBE_ROBOTS_PATH", std::nullopt};
  ScopedEnv conda_prefix_{"CONDA_PREFIX", std::nullopt};
};

TEST_F(ResolverTest, ExistingFileIsReturnedAsAbsolutePath) {
  const TempDir dir;
  const fs::path urdf = dir.Write("some/robot.urdf", "<robot/>");
  EXPECT_EQ(ResolveRobotModel(urdf.string()), urdf);

  // A relative path (contains '/') is made absolute against the working directory.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  const fs::path resolved = ResolveRobotModel("some/robot.urdf");
  fs::current_path(cwd);
  EXPECT_TRUE(resolved.is_absolute()) << resolved;
  EXPECT_TRUE(fs::equivalent(resolved, urdf));
}

TEST_F(ResolverTest, ExistingFileWithoutSlashOrSuffixIsAPath) {
  const TempDir dir;
  const fs::path file = dir.Write("mymodel", "<robot/>");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  fs::path resolved;
  EXPECT_NO_THROW(resolved = ResolveRobotModel("mymodel"));
  fs::current_path(cwd);
  EXPECT_TRUE(fs::equivalent(resolved, file));
}

TEST_F(ResolverTest, MissingPathIsAnErrorNamingIt) {
  const TempDir dir;
  const std::string missing = (dir.path() / "nope/model.urdf").string();
  const std::string message = ErrorOf([&] { (void)ResolveRobotModel(missing); });
  EXPECT_NE(message.find(missing), std::string::npos) << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;

  // A bare name ending in .urdf is a path too, never a robot name.
  const std::string bare = ErrorOf([] { (void)ResolveRobotModel("no_such_file_here.urdf"); });
  EXPECT_NE(bare.find("no_such_file_here.urdf"), std::string::npos) << bare;
  EXPECT_NE(bare.find(".urdf"), std::string::npos) << bare;
}

TEST_F(ResolverTest, DirectoryIsNotAModelButTheHintNamesItsModelFile) {
  const TempDir dir;
  const fs::path urdf = AddRobot(dir, "Bot");
  const std::string message =
      ErrorOf([&] { (void)ResolveRobotModel((dir.path() / "Bot").string()); });
  EXPECT_NE(message.find("is a directory"), std::string::npos) << message;
  EXPECT_NE(message.find(urdf.string()), std::string::npos) << message;
}

TEST_F(ResolverTest, EnvironmentDirectoriesComeFirstInTheirOrder) {
  const TempDir first;
  const TempDir second;
  AddRobot(first, "Bot");
  AddRobot(second, "Bot");
  const fs::path only_second = AddRobot(second, "OnlySecond");
  // The same robot name as the project-local install: the environment wins.
  const fs::path shadow = AddRobot(second, "iCubGenova04");

  const ScopedEnv env("WBE_ROBOTS_PATH", "/nonexistent/wbe/robots::" + first.path().string() +
                                             ":" + second.path().string());
  EXPECT_EQ(ResolveRobotModel("Bot"), first.path() / "Bot/model.urdf");
  EXPECT_EQ(ResolveRobotModel("OnlySecond"), only_second);
  EXPECT_EQ(ResolveRobotModel("iCubGenova04"), shadow);
}

TEST_F(ResolverTest, SearchDirectoriesFollowTheDocumentedOrder) {
  const TempDir env_dir;
  const TempDir conda;
  const ScopedEnv env("WBE_ROBOTS_PATH", env_dir.path().string());
  const ScopedEnv conda_env("CONDA_PREFIX", conda.path().string());

  const std::vector<fs::path> dirs = RobotSearchDirectories();
  const auto position = [&](const fs::path& dir) {
    const auto it = std::find_if(dirs.begin(), dirs.end(), [&](const fs::path& d) {
      return d.lexically_normal() == dir.lexically_normal();
    });
    return it == dirs.end() ? -1 : static_cast<int>(it - dirs.begin());
  };
  ASSERT_GE(dirs.size(), 5U);
  EXPECT_EQ(position(env_dir.path()), 0);
  EXPECT_EQ(position(kProjectRobots), 1);
  const int conda_at = position(conda.path() / "share/iCub/robots");
  const int usr_local_at = position("/usr/local/share/iCub/robots");
  const int usr_at = position("/usr/share/iCub/robots");
  EXPECT_GT(conda_at, 1);
  EXPECT_GT(usr_local_at, conda_at);
  EXPECT_GT(usr_at, usr_local_at);
  EXPECT_EQ(usr_at, static_cast<int>(dirs.size()) - 1);
}

TEST_F(ResolverTest, DuplicateDirectoriesAreSearchedOnce) {
  const TempDir dir;
  const ScopedEnv env("WBE_ROBOTS_PATH", dir.path().string() + ":" + dir.path().string() + "/");
  const std::vector<fs::path> dirs = RobotSearchDirectories();
  EXPECT_EQ(std::count_if(dirs.begin(), dirs.end(),
                          [&](const fs::path& d) {
                            std::error_code error;  // most system dirs do not exist
                            return fs::equivalent(d, dir.path(), error);
                          }),
            1);
}

TEST_F(ResolverTest, NotFoundListsEveryPlaceInOrderAndHowToInstall) {
  const TempDir dir;
  AddRobot(dir, "Alpha");
  AddRobot(dir, "Beta");
  dir.Write("NotARobot/readme.txt", "no model.urdf here");
  const ScopedEnv env("WBE_ROBOTS_PATH", dir.path().string());

  const std::string message = ErrorOf([] { (void)ResolveRobotModel("NoSuchRobot"); });
  EXPECT_NE(message.find("'NoSuchRobot' not found"), std::string::npos) << message;
  std::size_t last = 0;
  for (const fs::path& place : RobotSearchDirectories()) {
    const std::string expected = (place / "NoSuchRobot/model.urdf").string();
    const std::size_t at = message.find(expected);
    ASSERT_NE(at, std::string::npos) << "missing " << expected << " in:\n" << message;
    EXPECT_GE(at, last) << expected << " out of order in:\n" << message;
    last = at;
  }
  EXPECT_NE(message.find("CONDA_PREFIX not set"), std::string::npos) << message;
  EXPECT_NE(message.find("scripts/setup.sh"), std::string::npos) << message;
  EXPECT_NE(message.find("pip install --target"), std::string::npos) << message;
  EXPECT_NE(message.find("icub-models==3.2.0"), std::string::npos) << message;
  EXPECT_NE(message.find("WBE_ROBOTS_PATH"), std::string::npos) << message;
  EXPECT_NE(message.find("Available robots:"), std::string::npos) << message;
  EXPECT_NE(message.find(" Alpha"), std::string::npos) << message;
  EXPECT_NE(message.find(" Beta"), std::string::npos) << message;
  EXPECT_EQ(message.find("NotARobot"), std::string::npos) << message;
}

TEST_F(ResolverTest, UnsetEnvironmentIsReportedAndCaseTyposGetAHint) {
  const TempDir dir;
  AddRobot(dir, "Alpha");
  const ScopedEnv conda_env("CONDA_PREFIX", dir.path().string());  // no share/iCub/robots
  {
    const std::string message = ErrorOf([] { (void)ResolveRobotModel("NoSuchRobot"); });
    EXPECT_NE(message.find("$WBE_ROBOTS_PATH: not set"), std::string::npos) << message;
    EXPECT_NE(message.find((dir.path() / "share/iCub/robots").string()), std::string::npos)
        << message;
    EXPECT_EQ(message.find("CONDA_PREFIX not set"), std::string::npos) << message;
  }
  const ScopedEnv env("WBE_ROBOTS_PATH", dir.path().string());
  const std::string message = ErrorOf([] { (void)ResolveRobotModel("alpha"); });
  EXPECT_NE(message.find("Did you mean 'Alpha'?"), std::string::npos) << message;
}

TEST_F(ResolverTest, EmptyNameIsAnError) {
  const std::string message = ErrorOf([] { (void)ResolveRobotModel(""); });
  EXPECT_NE(message.find("no robot given"), std::string::npos) << message;
}

TEST_F(ResolverTest, FindsTheProjectLocalOfficialModels) {
  // Needs scripts/setup.sh to have installed icub-models into .deps/.
  const fs::path expected = kProjectRobots / "iCubGenova04/model.urdf";
  ASSERT_TRUE(fs::is_regular_file(expected))
      << expected << " missing: run scripts/setup.sh";
  EXPECT_EQ(ResolveRobotModel("iCubGenova04"), expected);
}

}  // namespace
}  // namespace wbe::resolver
