#include "service/replay_offsets.hpp"

#include "service/replay_output.hpp"

namespace wbe::service {

core::OffsetTracker MakeReplayTracker(const Config& config, core::Estimator* estimator) {
  const OffsetTrackingConfig& tracking = config.estimator.offset_tracking;
  const InitialOffsets initial =
      LoadInitialOffsets(tracking, config.base_directory, estimator->model());
  // Installs the preprocessing the tracker writes into (and the file's offsets, if any).
  estimator->SetOffsets(initial.offsets.empty() ? estimator->offsets() : initial.offsets);
  return core::OffsetTracker(estimator->model(), tracking.options,
                             estimator->options().sample_period, estimator->offsets(),
                             /*trusted=*/!initial.offsets.empty());
}

void AppendOffsetKeys(const core::Model& model, const core::OffsetTracker& tracker,
                      std::string* text) {
  if (!text->empty() && text->back() == '}') {
    text->pop_back();
  }
  const auto sensors = tracker.sensors();
  *text += ",\"ft_offsets\":{";
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    *text += s > 0 ? "," : "";
    EstimateWriter::AppendString(model.sensors()[s].name, text);
    *text += ":[";
    for (int a = 0; a < 6; ++a) {
      *text += a > 0 ? "," : "";
      EstimateWriter::AppendNumber(sensors[s].offset[a], text);
    }
    *text += ']';
  }
  *text += "},\"ft_offset_status\":{";
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    *text += s > 0 ? "," : "";
    EstimateWriter::AppendString(model.sensors()[s].name, text);
    *text += ':';
    EstimateWriter::AppendString(core::ToString(sensors[s].status), text);
  }
  *text += "}}";
}

}  // namespace wbe::service
