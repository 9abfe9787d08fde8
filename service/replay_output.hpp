#pragma once
/// Writing replay output records (docs/replay.md): one compact JSON object per input line, with
/// the keys of /work/shared/spec/replay-format.md in its order, numbers in the shortest form
/// that reads back to the same double.

#include <string>
#include <string_view>
#include <vector>

#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service {

class EstimateWriter {
 public:
  /// Setup: precomputes the quoted joint and frame names.
  explicit EstimateWriter(const core::Model& model);

  /// Appends {"t", "joint_torques", "external_joint_torques", "contact_wrenches"} (no newline).
  /// When a sensor is unhealthy or a sub-model's estimate is withheld the record is *flagged*:
  /// every value that depends on an invalid estimate is null and a "health" object lists the
  /// unhealthy sensors and the withheld sub-models ({"sensors": {...}, "submodels": {...}}).
  /// Returns true when the record is flagged.
  ///
  /// `optional_keys`: the record's optional keys (docs/replay.md, "Optional outputs", e.g.
  /// --locate's "located_contacts"), already formatted as `,"key":value...` by the caller with
  /// AppendKey, AppendNumber and AppendString into a buffer it reuses; written verbatim after
  /// "contact_wrenches" and before "health". Empty (the default): none.
  bool AppendEstimate(double t, const core::EstimatorOutput& out, std::string* text,
                      std::string_view optional_keys = {}) const;

  /// Appends `,"key":` (the start of an optional key; `key` is a plain ASCII literal).
  static void AppendKey(std::string_view key, std::string* text);

  /// Appends ,"located_contacts":[...] (docs/replay.md) when `out` carries located contacts:
  /// one entry per localised sub-model whose residual force is above the threshold.
  void AppendLocated(const core::EstimatorOutput& out, std::string* text) const;

  /// Appends {"t": t or null, "error": message}.
  static void AppendError(bool has_t, double t, std::string_view message, std::string* text);

  /// Shortest round-trip decimal form of a finite double; null otherwise.
  static void AppendNumber(double value, std::string* text);
  /// A JSON string literal; invalid UTF-8 becomes U+FFFD.
  static void AppendString(std::string_view value, std::string* text);

 private:
  const core::Model* model_;
  std::vector<std::string> joint_keys_;   ///< "\"name\":"
  std::vector<std::string> frame_keys_;   ///< "\"name\":"
  std::vector<std::string> sensor_keys_;  ///< "\"name\":"
  std::vector<std::string> submodel_keys_;  ///< "\"name\":"
};

}  // namespace wbe::service
