#pragma once
/// The `estimator.offset_tracking` section (docs/offset_tracking.md, docs/config.md) and the
/// offsets file it names: loaded at start, saved atomically (docs/offset_tracking.md,
/// "Persistence"). Setup code: allocates and throws ConfigError.

#include <filesystem>
#include <string>
#include <vector>

#include "wbe/core/cycle.hpp"
#include "wbe/core/model.hpp"
#include "wbe/core/offset_tracking.hpp"
#include "wbe/yaml/config_error.hpp"
#include "wbe/yaml/strict_yaml.hpp"

namespace wbe::service {

struct OffsetTrackingConfig {
  core::OffsetTrackingOptions options;  ///< enabled false by default
  /// The offsets file as written (relative to the configuration's directory); empty: none.
  std::string offsets_file;
  yaml::Location where;  ///< the section
};

/// Setup: reads the section strictly (unknown key, wrong type or range: ConfigError).
void ReadOffsetTracking(const yaml::Reader& reader, const YAML::Node& node,
                        const std::string& path, OffsetTrackingConfig* out);

/// Setup: one offset per model sensor from a YAML file `sensor: [fx, fy, fz, tx, ty, tz]`
/// [N, N m]. Every sensor of the model exactly once, no other key, six finite numbers: else a
/// ConfigError naming the file and the sensor.
std::vector<core::Vec6> LoadOffsetsFile(const std::filesystem::path& file,
                                        const core::Model& model);
/// Setup: writes the offsets (one per model sensor) to `file` atomically (a temporary beside
/// it, flushed, then renamed over it): a crash leaves the old file or the new one, never half.
/// Throws ConfigError when it cannot write.
void SaveOffsetsFile(const std::filesystem::path& file, const core::Model& model,
                     const std::vector<core::Vec6>& offsets);

/// Setup: the offsets file's path, relative paths against `base_directory`; empty: none.
std::filesystem::path OffsetsFilePath(const OffsetTrackingConfig& config,
                                      const std::filesystem::path& base_directory);

/// The offsets a run starts from.
struct InitialOffsets {
  std::vector<core::Vec6> offsets;  ///< one per model sensor; empty: no file (keep the config's)
  std::filesystem::path file;       ///< the offsets file; empty: none configured
};
/// Setup: reads the offsets file when it is configured and exists (a missing file is a first
/// run: it will be written on the first save). Throws ConfigError naming the file and sensor.
InitialOffsets LoadInitialOffsets(const OffsetTrackingConfig& config,
                                  const std::filesystem::path& base_directory,
                                  const core::Model& model);

/// Setup: when `force` or the section is enabled, installs the offsets file's values into the
/// cycle's estimator (when the file exists: trusted start) and enables tracking. Returns
/// whether tracking is on; `loaded` (optional) receives the file and the values read from it.
/// Throws ConfigError (the file) or core::EstimatorError.
bool SetUpOffsetTracking(const OffsetTrackingConfig& config,
                         const std::filesystem::path& base_directory, bool force,
                         core::EstimationCycle* cycle, InitialOffsets* loaded = nullptr);

}  // namespace wbe::service
