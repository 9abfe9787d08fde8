#pragma once
/// `wbe serve`'s status message (EstimatorStatus_ on <prefix>status, docs/dds.md "Status"):
/// the counters, per input its health, counts, age and matched writers, per limb its mode,
/// the active contact frames, the cycle time since the previous status and, when offset
/// tracking is on, each F/T sensor's offset and its tracking state (ServeOffsets).
///
/// Setup: the constructor and SetContacts. Cycle: AddCycleTime, Publish.

#include <cstdint>
#include <string>
#include <vector>

#include "service/dds/dds.hpp"
#include "service/dds/serve_inputs.hpp"
#include "service/dds/serve_log.hpp"
#include "service/dds/types.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/cycle.hpp"

namespace wbe::service::dds {

struct Topics;
struct ServiceCounters;
class ServeOffsets;

class ServeStatus {
 public:
  ServeStatus(const Participant& participant, const Topics& topics, const ServeInputs& inputs,
              const core::ControlCycle& control);

  /// Setup: the contact frames reported (at start and after set_contacts).
  void SetContacts(const std::vector<std::string>& frames);
  /// Cycle: one estimator cycle took `seconds`.
  void AddCycleTime(double seconds);

  /// What the status reports about the latest joint state.
  struct Latest {
    bool received = false;  ///< a joint state was received (since the start or restart)
    StampParts stamp{};
    double t = 0.0;          ///< its stamp [s]
    double stale_after = 0.0;
  };

  /// Cycle: fills and writes the status.
  void Publish(const ServiceCounters& counters, const Latest& latest, const ServeInputs& inputs,
               const core::CycleInputs& held, const core::EstimatorOutput& out,
               const core::ControlCycle& control, ServeOffsets* offsets, ServeLog* log);

 private:
  Writer<msg::EstimatorStatus> writer_;
  msg::EstimatorStatus status_{};
  std::vector<msg::InputStatus> input_status_;
  std::vector<msg::LimbStatus> limb_status_;
  std::vector<std::string> input_names_, limb_names_, contact_names_;
  std::vector<char*> contact_name_ptrs_;
  std::uint64_t number_ = 0;
  double cycle_last_ = 0.0, cycle_sum_ = 0.0, cycle_max_ = 0.0;
  std::uint64_t cycle_count_ = 0;
  char empty_[1] = "";
};

}  // namespace wbe::service::dds
