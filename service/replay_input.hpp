#pragma once
/// Parsing one line of a replay input (docs/replay.md, /work/shared/spec/replay-format.md) into
/// an EstimatorInput, with the strict checks the format asks for: unknown joint or sensor
/// names, a missing joint in q, a wrong-length vector, a non-finite number, a wrong type, a
/// duplicate key and malformed JSON each reject the line with a reason that names the key.
///
/// The JSON is read by simdjson (service/replay_json_fast.hpp), whose events drive a strict
/// state machine: no tree of our own, and once the buffers have grown to the longest line seen,
/// allocation only for error messages. One parser per thread.

#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"

namespace wbe::service {

template <class Handler>
class FastJsonLineReader;

/// One parsed input line.
struct ReplaySample {
  /// t, q, dq (0 when absent), ddq (0 when absent), imu (the base record), ft (the readings
  /// given on this line; the others are left as they were). ft_time and ft_temperature are
  /// not touched: the replay loop fills them (see docs/replay.md, "Staleness").
  core::EstimatorInput input;
  std::vector<char> ft_present;  ///< per model.sensors(): given on this line
  bool has_t = false;            ///< false: `t` is unknown (written as null on error)
  bool has_contacts = false;     ///< the line overrides the contacts
  std::vector<core::Contact> contacts;  ///< the override, when has_contacts
  /// Names of URDF F/T sensors that are not in use but were given readings (ignored).
  std::vector<int> unused_sensors_given;  ///< indexes into model.all_sensor_names()
  std::string error;                      ///< empty: the line is good
};

/// Setup: sizes a sample for the model (call once per slot; Parse reuses it).
ReplaySample MakeReplaySample(const core::Estimator& estimator);

class ReplayLineParser {
 public:
  /// Setup. `estimator` (its model and its contact rules, for per-line overrides) must outlive
  /// the parser; only its const, thread-safe CheckContacts is used. With the environment
  /// variable WBE_REPLAY_JSON=reference, every line is read by the hand-written reference
  /// reader (service/replay_json.hpp) instead of simdjson: for A/B checks and benchmarks.
  explicit ReplayLineParser(const core::Estimator& estimator);
  ~ReplayLineParser();
  ReplayLineParser(const ReplayLineParser&) = delete;
  ReplayLineParser& operator=(const ReplayLineParser&) = delete;

  /// Parses one line; returns false with sample->error set (and sample->t / has_t when `t`
  /// was readable) when the line is rejected.
  bool Parse(std::string_view line, ReplaySample* sample);

 private:
  struct Handler;
  const core::Model* model_;
  const core::Estimator* estimator_;
  std::unordered_map<std::string, int> joint_index_;
  std::unordered_map<std::string, int> sensor_index_;         ///< used sensors
  std::unordered_map<std::string, int> unused_sensor_index_;  ///< all_sensor_names() index
  std::unordered_map<std::string, int> frame_index_;
  std::unique_ptr<Handler> handler_;
  std::unique_ptr<FastJsonLineReader<Handler>> reader_;
  std::string key_buffer_;  ///< the JSON reader's string buffer
  bool reference_reader_ = false;  ///< WBE_REPLAY_JSON=reference
};

}  // namespace wbe::service
