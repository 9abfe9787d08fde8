#pragma once
/// Strict YAML reading for the sim's configuration files (internal to wbe_sim): every error
/// names the file, the line and column, and the key path; unknown and duplicate keys are errors.

#include <yaml-cpp/yaml.h>

#include <functional>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include "wbe/core/spatial.hpp"
#include "wbe/sim/config_error.hpp"

namespace wbe::sim {

class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  /// Parses text; a syntax error becomes a ConfigError with the position.
  [[nodiscard]] YAML::Node Parse(const std::string& text) const;

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] std::string Where(const YAML::Node& node) const;
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& path,
                         const std::string& message) const;

  void ExpectMap(const YAML::Node& node, const std::string& path) const;
  void ExpectSequence(const YAML::Node& node, const std::string& path) const;
  /// Visits each key of a mapping in file order; a key outside `allowed` (unless `allowed` is
  /// empty: any key) or a repeated key is an error at the key's line.
  void ForEach(const YAML::Node& map, const std::string& path,
               std::initializer_list<const char*> allowed,
               const std::function<void(const std::string& key, const YAML::Node& value,
                                        const std::string& key_path)>& visit) const;

  [[nodiscard]] double Double(const YAML::Node& node, const std::string& path) const;
  /// A double that must be > 0 (or >= 0 with allow_zero).
  [[nodiscard]] double Positive(const YAML::Node& node, const std::string& path,
                                bool allow_zero = false) const;
  [[nodiscard]] int Int(const YAML::Node& node, const std::string& path) const;
  [[nodiscard]] bool Bool(const YAML::Node& node, const std::string& path) const;
  [[nodiscard]] std::string String(const YAML::Node& node, const std::string& path) const;
  [[nodiscard]] std::vector<std::string> Strings(const YAML::Node& node,
                                                 const std::string& path) const;
  [[nodiscard]] std::vector<double> Doubles(const YAML::Node& node, const std::string& path,
                                            int expected_size = -1) const;
  [[nodiscard]] core::Vec3 Vector3(const YAML::Node& node, const std::string& path) const;

 private:
  std::string file_;
};

}  // namespace wbe::sim
