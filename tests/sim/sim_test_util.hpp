#pragma once
/// Shared helpers for the sim tests: the official iCub model (loaded once per process) and
/// comparisons that print both sides.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>

#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::sim::test {

/// iCubGenova04 with every F/T sensor selected (loading 213 links under ASan is slow: once).
inline const core::Model& Icub() {
  static const std::unique_ptr<core::Model> model = std::make_unique<core::Model>(
      core::Model::FromUrdfFile(resolver::ResolveRobotModel("iCubGenova04")));
  return *model;
}

inline std::filesystem::path SourcePath(const std::string& relative) {
  return std::filesystem::path(WBE_SOURCE_DIR) / relative;
}

/// max|a - b| <= tol.
template <typename A, typename B>
::testing::AssertionResult Near(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                double tol) {
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol) {
    return ::testing::AssertionSuccess();
  }
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]");
  return ::testing::AssertionFailure()
         << "max abs error " << err << " > " << tol << "\n actual:   " << a.transpose().format(fmt)
         << "\n expected: " << b.transpose().format(fmt);
}

}  // namespace wbe::sim::test
