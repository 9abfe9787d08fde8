#include "wbe/sim/meshes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace wbe::sim {

using core::Vec3;

std::vector<Vec3> ReducedHullPoints(const std::vector<Vec3>& points, int directions) {
  if (points.empty()) {
    return {};
  }
  // The six axes first (they fix the bounding box), then a Fibonacci spiral over the sphere.
  std::vector<Vec3> dirs = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                            -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
  const int n = std::max(directions - 6, 0);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  std::vector<std::size_t> chosen;
  chosen.reserve(dirs.size());
  for (const Vec3& d : dirs) {
    std::size_t best = 0;
    double best_value = points[0].dot(d);
    for (std::size_t k = 1; k < points.size(); ++k) {
      const double value = points[k].dot(d);
      if (value > best_value) {
        best_value = value;
        best = k;
      }
    }
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  std::vector<Vec3> out;
  out.reserve(chosen.size());
  for (std::size_t k : chosen) {
    out.push_back(points[k]);
  }
  return out;
}

}  // namespace wbe::sim
