#pragma once
/// `wbe serve`'s online F/T offset tracking (docs/offset_tracking.md, "wbe serve"): sets the
/// tracker up from estimator.offset_tracking and the offsets file, publishes the offsets on
/// <prefix>ft_offsets (one WrenchStamped per sensor, frame_id = the sensor, stamp = the input's)
/// and in the status, and runs freeze_offsets, reset_offsets and save_offsets.
///
/// Setup: the constructor (throws ConfigError naming the offsets file and the sensor,
/// core::EstimatorError, DdsError); Freeze, Reset, Save run between samples (may allocate).
/// Cycle: Publish, FillStatus (preallocated; no allocation, no throw).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/messages.hpp"
#include "service/dds/serve_log.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/cycle.hpp"

namespace wbe::service::dds {

struct Topics;

class ServeOffsets {
 public:
  /// Setup: when estimator.offset_tracking.enabled, loads the offsets file if it exists (a bad
  /// one throws ConfigError naming the file and the sensor; nothing is written), installs its
  /// values and enables tracking on `cycle`, and creates the ft_offsets writer (rate:
  /// dds.outputs.ft_offsets.rate_hz, default dds.status_rate_hz). Disabled: does nothing.
  ServeOffsets(const Participant& participant, const Topics& topics, const Config& config,
               core::EstimationCycle* cycle);

  /// Tracking is on (estimator.offset_tracking.enabled).
  [[nodiscard]] bool enabled() const { return cycle_->offset_tracker() != nullptr; }
  /// The offsets file (absolute or relative to the working directory); empty: none configured.
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }
  /// Whether the offsets file was loaded at start.
  [[nodiscard]] bool loaded() const { return loaded_; }
  /// Every how many estimated samples ft_offsets is written (0: never).
  [[nodiscard]] int every() const { return every_; }

  /// Cycle: counts an estimated sample and, when due, writes one WrenchStamped per sensor
  /// with the tracker's offsets, stamped `stamp`.
  void Publish(StampParts stamp, ServeLog* log);
  /// Cycle: the status' ft_offsets sequence (empty when tracking is off); points at storage
  /// owned here, valid until the next call.
  void FillStatus(msg::EstimatorStatus* status);

  /// freeze_offsets: stop (true) or resume (false) every update. Throws std::runtime_error
  /// when tracking is off.
  void Freeze(bool frozen);
  /// reset_offsets: back to the offsets of the start (the file's, else the configuration's
  /// ft.<sensor>.offset), trusted as at the start; unfreezes. Returns them as YAML lines.
  std::string Reset();
  /// save_offsets (also on clean shutdown and after a calibration): writes the tracker's
  /// offsets to the offsets file atomically. Throws ConfigError with the reason (no file
  /// configured, tracking off, cannot write). Returns the file written.
  std::filesystem::path Save();
  /// The tracker's offsets, one per sensor (allocates).
  [[nodiscard]] std::vector<core::Vec6> offsets() const;

 private:
  core::EstimationCycle* cycle_;
  std::filesystem::path file_;
  bool loaded_ = false;
  std::vector<core::Vec6> start_;  ///< the offsets of the start (reset_offsets)
  int every_ = 0;
  std::uint64_t sample_ = 0;
  Writer<msg::WrenchStamped> writer_;
  std::vector<std::unique_ptr<WrenchStampedBuilder>> builders_;  ///< per sensor
  std::vector<std::string> names_;
  std::vector<msg::FtOffsetStatus> status_;  ///< per sensor
};

/// Setup: "  <sensor>: [fx, fy, fz, tx, ty, tz]\n" per sensor (the command replies).
std::string OffsetsYaml(const core::Model& model, std::span<const core::Vec6> offsets);

}  // namespace wbe::service::dds
