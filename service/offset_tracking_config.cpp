#include "service/offset_tracking_config.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include <unistd.h>

namespace wbe::service {

void ReadOffsetTracking(const yaml::Reader& reader, const YAML::Node& node,
                        const std::string& path, OffsetTrackingConfig* out) {
  out->where = reader.Where(node, path);
  core::OffsetTrackingOptions& o = out->options;
  reader.ForEachKey(
      node, path,
      {"enabled", "time_constant", "contact_threshold", "noise_force", "noise_torque",
       "hold_after_contact", "unobservable_after", "track_drift", "supports", "offsets_file",
       "discard_before_contact"},
      [&](const std::string& key, const YAML::Node& value, const std::string& key_path) {
        if (key == "enabled") {
          o.enabled = reader.Bool(value, key_path);
        } else if (key == "time_constant") {
          o.time_constant = reader.Positive(value, key_path);
        } else if (key == "contact_threshold") {
          o.contact_threshold = reader.Positive(value, key_path);
        } else if (key == "noise_force") {
          o.noise_force = reader.Positive(value, key_path);
        } else if (key == "noise_torque") {
          o.noise_torque = reader.Positive(value, key_path);
        } else if (key == "hold_after_contact") {
          o.hold_after_contact = reader.Positive(value, key_path, /*allow_zero=*/true);
        } else if (key == "unobservable_after") {
          o.unobservable_after = reader.Positive(value, key_path);
        } else if (key == "track_drift") {
          o.track_drift = reader.Bool(value, key_path);
        } else if (key == "discard_before_contact") {
          o.discard_before_contact = reader.Positive(value, key_path, /*allow_zero=*/true);
        } else if (key == "supports") {
          std::vector<yaml::Location> where;
          o.supports.clear();
          reader.Names(value, key_path, &o.supports, &where);
        } else if (key == "offsets_file") {
          out->offsets_file = reader.String(value, key_path);
        }
      });
}

std::vector<core::Vec6> LoadOffsetsFile(const std::filesystem::path& file,
                                        const core::Model& model) {
  std::ifstream in(file);
  if (!in) {
    throw yaml::ConfigError(file.string() + ": cannot read the offsets file");
  }
  std::stringstream text;
  text << in.rdbuf();
  const yaml::Reader reader(file.string());
  const YAML::Node root = reader.Parse(text.str());
  if (!root.IsDefined() || root.IsNull() || !root.IsMap()) {
    throw yaml::ConfigError(file.string() +
                            ": an offsets file is a mapping sensor: [6 numbers]; got none");
  }
  const auto& sensors = model.sensors();
  std::vector<core::Vec6> offsets(sensors.size(), core::Vec6::Zero());
  std::vector<char> seen(sensors.size(), 0);
  std::string names;
  for (const core::FtSensor& s : sensors) {
    names += (names.empty() ? "" : ", ") + s.name;
  }
  reader.ForEachKey(root, "", {},
                    [&](const std::string& key, const YAML::Node& value,
                        const std::string& key_path) {
                      const auto s = model.FindSensor(key);
                      if (!s) {
                        reader.Fail(value, key_path,
                                    "sensor '" + key + "' is not a used F/T sensor of " +
                                        model.source() + " (used: " + names + ")");
                      }
                      // Vector<6>: six plain finite numbers, else an error at this key.
                      offsets[static_cast<std::size_t>(*s)] = reader.Vector<6>(value, key_path);
                      seen[static_cast<std::size_t>(*s)] = 1;
                    });
  std::string missing;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    if (!seen[i]) {
      missing += (missing.empty() ? "" : ", ") + sensors[i].name;
    }
  }
  if (!missing.empty()) {
    throw yaml::ConfigError(file.string() + ": no offsets for sensor(s) " + missing +
                            " (an offsets file names every used sensor)");
  }
  return offsets;
}

void SaveOffsetsFile(const std::filesystem::path& file, const core::Model& model,
                     const std::vector<core::Vec6>& offsets) {
  if (offsets.size() != model.sensors().size()) {
    throw yaml::ConfigError(file.string() + ": " + std::to_string(offsets.size()) +
                            " offsets for " + std::to_string(model.sensors().size()) +
                            " sensors; not written");
  }
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    if (!offsets[i].allFinite()) {
      throw yaml::ConfigError(file.string() + ": sensor '" + model.sensors()[i].name +
                              "' has a non-finite offset; not written");
    }
  }
  std::ostringstream text;
  text << "# F/T offsets [N, N m] of " << model.source()
       << ", each sensor's URDF frame and direction\n"
          "# (subtracted from the raw reading). Written by wbe; read by "
          "estimator.offset_tracking.offsets_file.\n";
  text << std::setprecision(17);
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    text << model.sensors()[i].name << ": [";
    for (int a = 0; a < 6; ++a) {
      text << (a == 0 ? "" : ", ") << offsets[i][a];
    }
    text << "]\n";
  }
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    const std::string s = text.str();
    const bool ok = f != nullptr && std::fwrite(s.data(), 1, s.size(), f) == s.size() &&
                    std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
    if (f != nullptr) {
      std::fclose(f);
    }
    if (!ok) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw yaml::ConfigError(file.string() + ": cannot write the offsets file (" +
                              tmp.string() + ")");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    throw yaml::ConfigError(file.string() + ": cannot replace the offsets file: " +
                            ec.message());
  }
}

std::filesystem::path OffsetsFilePath(const OffsetTrackingConfig& config,
                                      const std::filesystem::path& base_directory) {
  if (config.offsets_file.empty()) {
    return {};
  }
  const std::filesystem::path p(config.offsets_file);
  return p.is_absolute() ? p : (base_directory / p).lexically_normal();
}

InitialOffsets LoadInitialOffsets(const OffsetTrackingConfig& config,
                                  const std::filesystem::path& base_directory,
                                  const core::Model& model) {
  InitialOffsets out;
  out.file = OffsetsFilePath(config, base_directory);
  if (!out.file.empty() && std::filesystem::exists(out.file)) {
    out.offsets = LoadOffsetsFile(out.file, model);
  }
  return out;
}

bool SetUpOffsetTracking(const OffsetTrackingConfig& config,
                         const std::filesystem::path& base_directory, bool force,
                         core::EstimationCycle* cycle, InitialOffsets* loaded) {
  if (!force && !config.options.enabled) {
    return false;
  }
  InitialOffsets initial = LoadInitialOffsets(config, base_directory, cycle->model());
  if (!initial.offsets.empty()) {
    cycle->estimator().SetOffsets(initial.offsets);
  }
  cycle->EnableOffsetTracking(config.options, /*trusted=*/!initial.offsets.empty());
  if (loaded != nullptr) {
    *loaded = std::move(initial);
  }
  return true;
}

}  // namespace wbe::service
