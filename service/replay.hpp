#pragma once
/// `wbe replay`: the estimator over a recorded JSONL log, without DDS. Implements
/// /work/shared/spec/replay-format.md; the choices the spec leaves open are in docs/replay.md.
///
/// The input is streamed in chunks of lines: a reader thread reads one chunk ahead, each chunk
/// is parsed and estimated in parallel with OpenMP (one estimator per thread, built at setup),
/// and a writer thread writes it in input order while the next chunk runs. Memory is bounded
/// by the chunk, whatever the length of the log.

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace wbe::service {

/// A setup failure of the replay (bad flags, no contacts, a file that cannot be opened).
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReplayOptions {
  std::string model;         ///< --model: robot name or URDF path; empty: robot.model
  std::string input = "-";   ///< --input; "-" is stdin
  std::string output = "-";  ///< --output; "-" is stdout
  /// --config; empty: none, unless `model` is empty too, in which case the default
  /// configuration (config/icub.yaml, or the copy embedded in the binary) is used.
  std::string config;
  std::optional<std::string> base_frame;              ///< --base-frame
  std::optional<std::vector<std::string>> sensors;    ///< --sensors
  std::optional<std::vector<std::string>> contacts;   ///< --contacts
  int threads = 0;                 ///< 0: OpenMP's default (OMP_NUM_THREADS)
  std::size_t chunk_lines = 1024;  ///< lines read, estimated and written per step
  bool progress = false;           ///< a progress line on `err` (for a terminal)
  /// --track-offsets: online offset tracking (in order, one thread) and the "ft_offsets",
  /// "ft_offset_status" keys per line.
  bool track_offsets = false;
  /// --locate: contact localisation on (estimator.localisation; its sub_models, else every
  /// sub-model that does not hold the base link), "located_contacts" in each line.
  bool locate = false;
};

struct ReplaySummary {
  std::size_t lines = 0;     ///< input lines, one output line each
  std::size_t rejected = 0;  ///< lines answered with {"t", "error"}
  std::size_t flagged = 0;   ///< lines with withheld estimates (an unhealthy sensor)
  int threads = 1;           ///< threads that estimated
  bool sequential = false;   ///< samples were dependent (filters), so estimated in order
  double seconds = 0.0;      ///< wall time of the loop
  /// The signal (SIGINT, SIGTERM) that stopped the run between two chunks, 0 if none: `lines`
  /// output lines were written, each complete (service/signals.hpp).
  int stop_signal = 0;
  /// 128 + stop_signal when stopped; else 0 when every line was estimated cleanly, 1 otherwise
  /// (the spec's "non-zero").
  [[nodiscard]] int ExitCode() const {
    if (stop_signal != 0) {
      return 128 + stop_signal;
    }
    return rejected + flagged > 0 ? 1 : 0;
  }
};

/// Setup + run over open streams; `input_name` names the input in messages. Line-level
/// problems go to `err` with their line numbers and never stop the run. Throws ReplayError,
/// ConfigError, core::ModelError or core::EstimatorError (with context) on setup failures.
ReplaySummary RunReplay(const ReplayOptions& options, std::istream& in,
                        const std::string& input_name, std::ostream& out, std::ostream& err);

/// The command: opens --input/--output ("-" for stdin/stdout), runs, reports a summary on
/// `err`. Returns the exit status: 0 all lines estimated, 1 some lines rejected or flagged,
/// 2 a setup error (reported on `err`).
int RunReplayCommand(const ReplayOptions& options, std::ostream& err);

}  // namespace wbe::service
