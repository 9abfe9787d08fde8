#pragma once
/// The in-process plant as a front end of the estimation cycle (the experiment rig's, and the
/// three-front-end test's): one plant sample becomes the cycle's inputs. The plant carries
/// everything a transport could: the joints' accelerations and the base's angular
/// acceleration, every F/T sensor at every step, stamped with the sample's time.

#include <span>
#include <vector>

#include "wbe/core/cycle.hpp"

namespace wbe::sim {
struct SimSample;
}

namespace wbe::service {

/// Cycle: pushes sample `s` into `cycle` and runs it (EstimationCycle::Run's status). The IMU
/// is the base's motion: the cycle's estimator must have its imu_frame at the base link.
/// `plant_sensor[k]`: the plant's sensor index of the cycle's sensor k (the plant's model may
/// cut at more sensors than the estimator uses); empty: the same sensors. The joints are the
/// same (both models order the moving joints by name).
core::Status EstimateFromPlant(const sim::SimSample& s, std::span<const int> plant_sensor,
                               core::EstimationCycle* cycle);

/// Setup: plant_sensor for EstimateFromPlant, by name; throws std::runtime_error naming a
/// sensor of `estimation` that `plant` lacks, or a joint mismatch.
std::vector<int> PlantSensorMap(const core::Model& plant, const core::Model& estimation);

}  // namespace wbe::service
