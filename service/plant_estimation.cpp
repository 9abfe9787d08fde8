#include "service/plant_estimation.hpp"

#include <stdexcept>
#include <string>

#include "wbe/sim/simulation.hpp"

namespace wbe::service {

core::Status EstimateFromPlant(const sim::SimSample& s, std::span<const int> plant_sensor,
                               core::EstimationCycle* cycle) {
  core::CycleInputs& inputs = cycle->inputs();
  inputs.PushImu(s.t, s.base_proper_acceleration, s.base_angular_velocity,
                 &s.base_angular_acceleration);
  const std::size_t n = plant_sensor.empty() ? s.ft.size() : plant_sensor.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t from = plant_sensor.empty() ? i : static_cast<std::size_t>(plant_sensor[i]);
    inputs.PushFt(static_cast<core::SensorIndex>(i), s.t, s.ft[from]);
  }
  core::EstimatorInput& in = cycle->joint_input();
  in.q = s.q;
  in.dq = s.dq;
  in.ddq = s.ddq;
  return cycle->Run(s.t, true);
}

std::vector<int> PlantSensorMap(const core::Model& plant, const core::Model& estimation) {
  if (plant.nq() != estimation.nq()) {
    throw std::runtime_error("the plant's model has " + std::to_string(plant.nq()) +
                             " moving joints, the estimator's " +
                             std::to_string(estimation.nq()));
  }
  for (int j = 0; j < plant.nq(); ++j) {
    if (plant.joints()[j].name != estimation.joints()[j].name) {
      throw std::runtime_error("joint " + std::to_string(j) + " is '" + plant.joints()[j].name +
                               "' in the plant's model and '" + estimation.joints()[j].name +
                               "' in the estimator's");
    }
  }
  std::vector<int> map;
  for (const core::FtSensor& sensor : estimation.sensors()) {
    const auto index = plant.FindSensor(sensor.name);
    if (!index) {
      throw std::runtime_error("the plant does not simulate F/T sensor '" + sensor.name + "'");
    }
    map.push_back(static_cast<int>(*index));
  }
  return map;
}

}  // namespace wbe::service
