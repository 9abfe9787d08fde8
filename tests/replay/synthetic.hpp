#pragma once
/// Physically consistent replay samples with known answers, made with the core model only
/// (RNEA, SensorWrench, FrameJacobian), never with the estimator:
///   * random q (within limits), dq, ddq, base motion (any orientation, moving);
///   * random contact wrenches at every contact frame except the one in the base's sub-model,
///     whose wrench is whatever balances the whole body;
///   * the F/T readings those wrenches produce, and the true joint torques, tau_e and contact
///     wrenches.
/// Used by replay_test and by the `replay_generate` program (docs/replay.md).

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"

namespace wbe::replay_test {

struct SyntheticSample {
  double t = 0.0;
  core::VecX q, dq, ddq;
  core::BaseMotion base;          ///< of the base link, base coordinates
  std::vector<core::Vec6> ft;     ///< per model.sensors(), URDF frame and direction
  // truth
  core::VecX joint_torques;
  core::VecX external_joint_torques;
  std::vector<core::Vec6> contact_wrenches;  ///< per contact, in the contact frame
};

class SyntheticGenerator {
 public:
  /// Setup. `contacts`: one frame per sub-model (the estimator's default contact set).
  SyntheticGenerator(const core::Model& model, const std::vector<std::string>& contacts,
                     std::uint64_t seed);

  /// Draws sample at time t. `wrench_scale` scales the random wrenches at the contacts other
  /// than the balancing one; `pure_forces` makes their moments zero (pure forces at the frame
  /// origins).
  SyntheticSample Next(double t, double wrench_scale = 1.0, bool pure_forces = false);

  /// One replay input line (no newline), full precision.
  [[nodiscard]] std::string InputLine(const SyntheticSample& sample) const;
  /// The replay output line the estimator should produce (no newline), full precision.
  [[nodiscard]] std::string TruthLine(const SyntheticSample& sample) const;

  [[nodiscard]] const std::vector<core::FrameIndex>& contacts() const { return contacts_; }

 private:
  const core::Model* model_;
  core::Data data_;
  std::vector<core::FrameIndex> contacts_;
  int balancing_contact_ = -1;  ///< index into contacts_ of the base sub-model's contact
  std::mt19937_64 rng_;
  core::Mat6X J_;
};

/// Shortest round-trip decimal form of a double.
std::string FormatDouble(double value);

}  // namespace wbe::replay_test
