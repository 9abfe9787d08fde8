#include "service/dds/serve_offsets.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "service/dds/serve.hpp"
#include "service/offset_tracking_config.hpp"
#include "service/serve_config.hpp"

namespace wbe::service::dds {

namespace {

/// Every how many samples ft_offsets is written: dds.outputs.ft_offsets.rate_hz when given,
/// else the status rate (rounded to a whole number of samples, at least every sample).
int FtOffsetsEvery(const Config& config) {
  const double period = config.estimator.sample_period;
  for (const OutputRate& rate : config.dds.output_rates) {
    if (rate.topic == "ft_offsets") {
      return OutputEvery(config.dds, "ft_offsets", period);
    }
  }
  return std::max(1, static_cast<int>(std::lround(1.0 / (period * config.dds.status_rate_hz))));
}

}  // namespace

std::string OffsetsYaml(const core::Model& model, std::span<const core::Vec6> offsets) {
  std::ostringstream text;
  text.precision(17);
  for (std::size_t s = 0; s < offsets.size() && s < model.sensors().size(); ++s) {
    text << "  " << model.sensors()[s].name << ": [";
    for (int i = 0; i < 6; ++i) {
      text << (i ? ", " : "") << offsets[s][i];
    }
    text << "]\n";
  }
  return text.str();
}

ServeOffsets::ServeOffsets(const Participant& participant, const Topics& topics,
                           const Config& config, core::EstimationCycle* cycle)
    : cycle_(cycle) {
  const OffsetTrackingConfig& tracking = config.estimator.offset_tracking;
  InitialOffsets initial;
  if (!SetUpOffsetTracking(tracking, config.base_directory, /*force=*/false, cycle, &initial)) {
    return;
  }
  file_ = initial.file;
  loaded_ = !initial.offsets.empty();
  start_ = cycle->estimator().offsets();
  every_ = FtOffsetsEvery(config);
  const core::Model& model = cycle->model();
  for (const core::FtSensor& s : model.sensors()) {
    names_.push_back(s.name);
    builders_.push_back(std::make_unique<WrenchStampedBuilder>(s.name));
  }
  status_.resize(names_.size());
  for (std::size_t s = 0; s < names_.size(); ++s) {
    status_[s].name = names_[s].data();
  }
  if (every_ > 0) {
    // One sample per sensor per publication on one keyless topic: a history of one would let
    // a slow link drop all but the last sensor's.
    QosSpec qos = OutputQos(config.dds);
    qos.depth = std::max(qos.depth, static_cast<int>(names_.size()));
    writer_ = Writer<msg::WrenchStamped>(participant, topics.ft_offsets, qos);
  }
}

void ServeOffsets::Publish(StampParts stamp, ServeLog* log) {
  const core::OffsetTracker* tracker = cycle_->offset_tracker();
  if (tracker == nullptr || every_ <= 0) {
    return;
  }
  ++sample_;
  if ((sample_ - 1) % static_cast<std::uint64_t>(every_) != 0) {
    return;
  }
  const auto sensors = tracker->sensors();
  for (std::size_t s = 0; s < builders_.size() && s < sensors.size(); ++s) {
    builders_[s]->Set(stamp, sensors[s].offset);
    if (writer_.Write(builders_[s]->message()) < 0) {
      log->Line(LogKey::kPublish, "cannot publish on %s", writer_.topic_name().c_str());
    }
  }
}

void ServeOffsets::FillStatus(msg::EstimatorStatus* status) {
  const core::OffsetTracker* tracker = cycle_->offset_tracker();
  if (tracker == nullptr) {
    status->ft_offsets = {0, 0, nullptr, false};
    return;
  }
  const auto sensors = tracker->sensors();
  const std::size_t n = std::min(sensors.size(), status_.size());
  for (std::size_t s = 0; s < n; ++s) {
    msg::FtOffsetStatus& o = status_[s];
    // Static storage (core's string literals), never written through: the C type wants char*.
    o.status = const_cast<char*>(core::ToString(sensors[s].status).data());
    const core::Vec6& v = sensors[s].offset;
    o.offset.force = {v[0], v[1], v[2]};
    o.offset.torque = {v[3], v[4], v[5]};
  }
  status->ft_offsets = {static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n),
                        status_.data(), false};
}

void ServeOffsets::Freeze(bool frozen) {
  core::OffsetTracker* tracker = cycle_->offset_tracker();
  if (tracker == nullptr) {
    throw std::runtime_error(
        "offset tracking is off (estimator.offset_tracking.enabled: false)");
  }
  tracker->Freeze(frozen);
}

std::string ServeOffsets::Reset() {
  core::OffsetTracker* tracker = cycle_->offset_tracker();
  if (tracker == nullptr) {
    throw std::runtime_error(
        "offset tracking is off (estimator.offset_tracking.enabled: false)");
  }
  tracker->Reset(start_, /*trusted=*/loaded_);
  cycle_->estimator().SetOffsets(start_);  // from the next sample on
  return OffsetsYaml(cycle_->model(), start_);
}

std::vector<core::Vec6> ServeOffsets::offsets() const {
  std::vector<core::Vec6> out;
  if (const core::OffsetTracker* tracker = cycle_->offset_tracker()) {
    for (const core::SensorOffset& s : tracker->sensors()) {
      out.push_back(s.offset);
    }
  }
  return out;
}

std::filesystem::path ServeOffsets::Save() {
  if (cycle_->offset_tracker() == nullptr) {
    throw ConfigError("offset tracking is off (estimator.offset_tracking.enabled: false)");
  }
  if (file_.empty()) {
    throw ConfigError("no offsets file configured (estimator.offset_tracking.offsets_file)");
  }
  SaveOffsetsFile(file_, cycle_->model(), offsets());
  return file_;
}

}  // namespace wbe::service::dds
