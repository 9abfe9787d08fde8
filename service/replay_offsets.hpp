#pragma once
/// `wbe replay --track-offsets`: the online offset tracker over a replay, and the record's
/// "ft_offsets" and "ft_offset_status" keys (the replay format's "Optional outputs").

#include <optional>
#include <string>

#include "service/config.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/offset_tracking.hpp"

namespace wbe::service {

/// Setup: the tracker for `estimator` (the offsets file's values installed when it exists),
/// with the configuration's estimator.offset_tracking options (enabled or not: the flag asks).
/// Throws ConfigError or core::EstimatorError.
core::OffsetTracker MakeReplayTracker(const Config& config, core::Estimator* estimator);

/// Cycle-grade (may grow `text` only): inserts ,"ft_offsets":{sensor:[6]},"ft_offset_status":
/// {sensor:"tracking"|...} before the record's closing brace.
void AppendOffsetKeys(const core::Model& model, const core::OffsetTracker& tracker,
                      std::string* text);

}  // namespace wbe::service
