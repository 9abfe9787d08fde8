#pragma once
/// Deterministic inputs shared by the wbe and Pinocchio benchmarks. Plain C++ (no Eigen, no wbe or
/// Pinocchio types), so translation units built with different flags and libraries can share it
/// and produce bit-identical numbers: every value is drawn per joint *name*, independent of either
/// library's joint order.

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace wbe::bench {

inline constexpr std::uint64_t kSeed = 20240611;
inline constexpr double kGravity = 9.81;  ///< [m/s^2], along world -z, as in both libraries

/// A moving joint's name and position limits [rad] (lower >= upper means no limits).
struct JointRange {
  std::string name;
  double lower = 0.0;
  double upper = 0.0;
};

/// One joint's position [rad], velocity [rad/s] and acceleration [rad/s^2].
struct JointInput {
  double q = 0.0;
  double dq = 0.0;
  double ddq = 0.0;
};

/// The floating base's state, all in base-link coordinates except the orientation.
struct BaseInput {
  std::array<double, 4> quat_xyzw{0.0, 0.0, 0.0, 1.0};  ///< R_world_base, unit quaternion
  std::array<double, 3> angular_velocity{};             ///< w [rad/s], base coordinates
  std::array<double, 3> angular_acceleration{};         ///< dw/dt [rad/s^2], base coordinates
  /// Classical acceleration of the base origin, base coordinates, gravity NOT included [m/s^2].
  std::array<double, 3> linear_acceleration{};

  /// R_world_base (row-major) from the quaternion.
  [[nodiscard]] std::array<double, 9> Rotation() const {
    const double x = quat_xyzw[0];
    const double y = quat_xyzw[1];
    const double z = quat_xyzw[2];
    const double w = quat_xyzw[3];
    return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
            2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
            2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  }
  /// What an accelerometer at the base origin reads (a - g in base coordinates), g = -kGravity z_W.
  [[nodiscard]] std::array<double, 3> ProperAcceleration() const {
    const std::array<double, 9> R = Rotation();
    // R^T * [0, 0, -g] is the third row of R (i.e. R(2, i)) times -g.
    return {linear_acceleration[0] + kGravity * R[6], linear_acceleration[1] + kGravity * R[7],
            linear_acceleration[2] + kGravity * R[8]};
  }
};

/// splitmix64: a tiny, fully specified generator (std distributions differ between libraries).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) {
    const double u = static_cast<double>(Next() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }

 private:
  std::uint64_t state_;
};

/// q uniform within the limits (shrunk 10 % from each end; [-1, 1] rad without limits), dq in
/// [-1, 1] rad/s, ddq in [-2, 2] rad/s^2. Keyed and drawn in name order.
inline std::map<std::string, JointInput> MakeJointInputs(const std::vector<JointRange>& joints,
                                                         std::uint64_t seed = kSeed) {
  std::map<std::string, JointRange> by_name;
  for (const JointRange& joint : joints) {
    by_name.emplace(joint.name, joint);
  }
  Rng rng(seed);
  std::map<std::string, JointInput> out;
  for (const auto& [name, range] : by_name) {
    double lo = -1.0;
    double hi = 1.0;
    if (range.lower < range.upper) {
      const double margin = 0.1 * (range.upper - range.lower);
      lo = range.lower + margin;
      hi = range.upper - margin;
    }
    JointInput input;
    input.q = rng.Uniform(lo, hi);
    input.dq = rng.Uniform(-1.0, 1.0);
    input.ddq = rng.Uniform(-2.0, 2.0);
    out.emplace(name, input);
  }
  return out;
}

/// A tilted, rotating, accelerating base.
inline BaseInput MakeBaseInput(std::uint64_t seed = kSeed + 1) {
  Rng rng(seed);
  BaseInput base;
  double norm = 0.0;
  for (double& c : base.quat_xyzw) {
    c = rng.Uniform(-1.0, 1.0);
    norm += c * c;
  }
  norm = std::sqrt(norm);
  for (double& c : base.quat_xyzw) {
    c /= norm;
  }
  for (double& c : base.angular_velocity) {
    c = rng.Uniform(-1.0, 1.0);
  }
  for (double& c : base.angular_acceleration) {
    c = rng.Uniform(-2.0, 2.0);
  }
  for (double& c : base.linear_acceleration) {
    c = rng.Uniform(-2.0, 2.0);
  }
  return base;
}

/// The frame whose Jacobian both benchmarks time.
inline constexpr const char* kJacobianFrame = "l_hand";
/// The robot both benchmarks load.
inline constexpr const char* kRobot = "iCubGenova04";

}  // namespace wbe::bench
