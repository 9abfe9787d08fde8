#pragma once
/// Helpers for the service tests: scratch directories, environment overrides, child processes.

#include <filesystem>
#include <optional>
#include <string>

namespace wbe::service::testing {

/// A fresh empty directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// Writes `text` to path()/relative (creating directories) and returns the full path.
  std::filesystem::path Write(const std::filesystem::path& relative, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

/// Sets (or, with std::nullopt, unsets) an environment variable for the scope's lifetime.
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const std::optional<std::string>& value);
  ~ScopedEnv();
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

struct ProcessResult {
  int exit_code = -1;  ///< -1 when the child did not exit normally (e.g. a signal)
  std::string out;
  std::string err;
};

/// Runs `command` through /bin/sh, capturing stdout and stderr separately.
ProcessResult RunCommand(const std::string& command);

/// Single-quotes `text` for /bin/sh.
std::string ShellQuote(const std::string& text);

}  // namespace wbe::service::testing
