#pragma once
/// Shared helpers for the core tests: fixture paths, the official iCub models, seeded random
/// inputs, and relative-tolerance comparisons that print both sides on failure.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::core::test {

/// A file under tests/core/fixtures.
inline std::filesystem::path FixturePath(const std::string& name) {
  return std::filesystem::path(WBE_TEST_FIXTURES) / name;
}

/// The official model.urdf of a robot in the icub-models package (e.g. "iCubGenova04").
inline std::filesystem::path RobotUrdf(const std::string& robot) {
  return resolver::ResolveRobotModel(robot);
}

/// The icub-models robots directory (holds <robot>/model.urdf).
inline std::filesystem::path RobotsDirectory() {
  return RobotUrdf("iCubGenova04").parent_path().parent_path();
}

/// Models are loaded once per process and shared: loading a 213-link URDF under ASan is slow.
/// `sensors` is "*" for the default (every sensor), "" for none, else comma-separated names.
inline const Model& CachedRobot(const std::string& robot, const std::string& base_link = "",
                                const std::string& sensors = "*") {
  static std::map<std::string, std::unique_ptr<Model>> cache;
  const std::string key = robot + "|" + base_link + "|" + sensors;
  auto it = cache.find(key);
  if (it == cache.end()) {
    ModelOptions options;
    options.base_link = base_link;
    if (sensors != "*") {
      std::vector<std::string> names;
      std::stringstream stream(sensors);
      for (std::string name; std::getline(stream, name, ',');) {
        names.push_back(name);
      }
      options.sensors = names;
    }
    it = cache.emplace(key, std::make_unique<Model>(Model::FromUrdfFile(RobotUrdf(robot), options)))
             .first;
  }
  return *it->second;
}

/// max|a - b| <= rel_tol * max(1, max|b|): relative for large values, absolute near zero.
template <typename DerivedA, typename DerivedB>
::testing::AssertionResult AllNear(const Eigen::MatrixBase<DerivedA>& a,
                                   const Eigen::MatrixBase<DerivedB>& b, double rel_tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size " << a.rows() << "x" << a.cols() << " vs "
                                         << b.rows() << "x" << b.cols();
  }
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (std::isfinite(err) && err <= rel_tol * scale) {
    return ::testing::AssertionSuccess();
  }
  Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "[", "]");
  return ::testing::AssertionFailure()
         << "max abs error " << err << " > " << rel_tol << " * " << scale << "\nactual:\n"
         << a.format(fmt) << "\nexpected:\n"
         << b.format(fmt) << "\ndifference:\n"
         << (a - b).format(fmt);
}

/// Seeded generator: every random test is reproducible.
inline std::mt19937& Rng() {
  static std::mt19937 rng(20240611u);
  return rng;
}

/// Reseeds Rng() before every test from the test's full name (FNV-1a), so a test draws the same
/// numbers whether ctest runs it alone or the whole binary runs.
class ReseedPerTest : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo& info) override {
    const std::string name = std::string(info.test_suite_name()) + "." + info.name();
    std::uint32_t hash = 2166136261u;
    for (const char c : name) {
      hash = (hash ^ static_cast<unsigned char>(c)) * 16777619u;
    }
    Rng().seed(hash);
  }
};
inline const bool kReseedPerTestRegistered = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new ReseedPerTest);
  return true;
}();

/// Uniform entries in [-scale, scale].
inline VecX RandomVector(int n, double scale, std::mt19937& rng = Rng()) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VecX v(n);
  for (int i = 0; i < n; ++i) {
    v[i] = u(rng);
  }
  return v;
}

inline Vec3 RandomVec3(double scale, std::mt19937& rng = Rng()) {
  return RandomVector(3, scale, rng);
}

/// A random base motion: proper acceleration near an upright rest, modest rotation.
inline BaseMotion RandomBaseMotion(std::mt19937& rng = Rng()) {
  BaseMotion base;
  base.proper_acceleration = Vec3(0.0, 0.0, 9.81) + RandomVec3(3.0, rng);
  base.angular_velocity = RandomVec3(1.5, rng);
  base.angular_acceleration = RandomVec3(4.0, rng);
  return base;
}

/// URDF rotation from fixed-axis roll, pitch, yaw, built with Eigen (independent of the core).
inline Mat3 RpyRotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

/// Rotation vector (axis * angle) of R, angle in [0, pi].
inline Vec3 LogRotation(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// Cross-product matrix, written here so the tests do not lean on the core's Skew().
inline Mat3 Hat(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// The message of the ModelError thrown by `f`, or "" (with a test failure) if none is thrown.
template <typename F>
std::string ModelErrorMessage(F&& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected wbe::core::ModelError, got another std::exception: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected wbe::core::ModelError, nothing was thrown";
  return "";
}

/// EXPECT_PRED_FORMAT2 helper: `haystack` contains `needle` (gmock is not packaged here).
inline ::testing::AssertionResult Contains(const char* haystack_expr, const char* needle_expr,
                                           const std::string& haystack,
                                           const std::string& needle) {
  if (haystack.find(needle) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << haystack_expr << " does not contain " << needle_expr
                                       << "\n  text:   \"" << haystack << "\"\n  wanted: \""
                                       << needle << "\"";
}
#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_PRED_FORMAT2(::wbe::core::test::Contains, haystack, needle)

}  // namespace wbe::core::test
