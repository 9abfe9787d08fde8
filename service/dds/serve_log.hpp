#pragma once
/// `wbe serve`'s diagnostics: one line per key at most once a second, with the count of the
/// lines suppressed since (a fault at 1 kHz must not flood the log).

#include <array>
#include <chrono>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <functional>

#include "service/dds/messages.hpp"

namespace wbe::service::dds {

/// Monotonic clock the service uses for staleness and status timing (injectable for tests).
using Clock = std::function<std::chrono::steady_clock::time_point()>;

/// The keys of the rate-limited log: one per InputFault, then these.
enum class LogKey : std::size_t {
  kEstimator = kInputFaultCount,
  kPublish,
  kCommand,
  kStale,
  kRecovered,
  kRestart,
  kControl,
  kSetpoints,  ///< the setpoints reached zero (docs/late_samples.md)
  kCount
};

class ServeLog {
 public:
  /// Setup: lines go to `file` (stderr in `wbe serve`), timed by `clock`.
  ServeLog(std::FILE* file, Clock clock) : file_(file), clock_(std::move(clock)) {}

  /// Cycle: a line "wbe serve: <format>" for `key` unless one was written less than a second
  /// ago (then it is counted and said with the next one).
  template <class... Args>
  void Line(std::size_t key, const char* format, Args... args) {
    Limit& limit = limits_[key];
    const auto now = clock_();
    if (limit.ever && now - limit.last < std::chrono::seconds(1)) {
      ++limit.suppressed;
      return;
    }
    std::fprintf(file_, "wbe serve: ");
    if constexpr (sizeof...(Args) == 0) {
      std::fputs(format, file_);
    } else {
      std::fprintf(file_, format, args...);
    }
    if (limit.suppressed > 0) {
      std::fprintf(file_, " (and %" PRIu64 " more since the last such message)", limit.suppressed);
    }
    std::fprintf(file_, "\n");
    std::fflush(file_);
    limit.ever = true;
    limit.last = now;
    limit.suppressed = 0;
  }
  template <class... Args>
  void Line(LogKey key, const char* format, Args... args) {
    Line(static_cast<std::size_t>(key), format, args...);
  }

  /// Setup-grade: an unlimited line (startup notes).
  template <class... Args>
  void Note(const char* format, Args... args) {
    std::fprintf(file_, "wbe serve: ");
    if constexpr (sizeof...(Args) == 0) {
      std::fputs(format, file_);
    } else {
      std::fprintf(file_, format, args...);
    }
    std::fprintf(file_, "\n");
    std::fflush(file_);
  }

  [[nodiscard]] std::chrono::steady_clock::time_point now() const { return clock_(); }

 private:
  struct Limit {
    std::chrono::steady_clock::time_point last{};
    bool ever = false;
    std::uint64_t suppressed = 0;
  };
  std::FILE* file_;
  Clock clock_;
  std::array<Limit, static_cast<std::size_t>(LogKey::kCount)> limits_{};
};

}  // namespace wbe::service::dds
