#pragma once
/// The one error type of every wbe configuration file (icub.yaml, motors, actuators,
/// scenarios): what() reads "file:line:col: key.path: message" (docs/config.md, "Errors").

#include <stdexcept>
#include <string>

namespace wbe::yaml {

/// Thrown by every configuration loader at setup, never in a cycle.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a value was written: file, 1-based line and column, and its key path
/// ("estimator.contacts[2].frame"). line == 0: not written in a file (a default, or a
/// command-line flag: file "command line", key "--contacts").
struct Location {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key;
  bool defaulted = false;  ///< a built-in default, not written anywhere
  /// "file:line:col: key", "file: key" or, for a default, "file: key (default)"; without a
  /// key, "file:line:col" or "file".
  [[nodiscard]] std::string Describe() const;
};

}  // namespace wbe::yaml
