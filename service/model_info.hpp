#pragma once
/// `wbe model-info`: what a robot model contains, as text for people or JSON for tools (setup).

#include <ostream>

#include <nlohmann/json.hpp>

#include "wbe/core/model.hpp"

namespace wbe::service {

/// The whole model description as one JSON object (SI units):
///   robot, source (the URDF file), base_link, total_mass_kg,
///   counts {joints, bodies, frames, sensors, submodels},
///   joints[]  {index, name, type, parent_link, child_link, axis, lower, upper (null without
///              limits), velocity_limit, effort_limit (0 when the URDF gives none), units},
///   sensors[] {index, name, joint, parent_link, child_link, frame, frame_kind, direction,
///              parent_side_submodel, child_side_submodel},
///   unselected_sensors[] (names; their joints are rigid),
///   submodels[] {index, name, mass_kg, bodies[], links[], sensors[] {sensor, side},
///                contact_frames[] (every frame of the sub-model)}.
nlohmann::json ModelInfoJson(const core::Model& model);

/// A short human-readable summary with aligned columns: joints, F/T sensors, sub-models (with a
/// few of their candidate contact frames; --json lists all) and the total mass.
void PrintModelInfo(const core::Model& model, std::ostream& out);

}  // namespace wbe::service
