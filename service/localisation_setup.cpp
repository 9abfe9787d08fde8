#include "service/localisation_setup.hpp"

#include <algorithm>
#include <sstream>

namespace wbe::service {

void EnableLocalisation(const core::Model& model, Config* config) {
  Config::Estimator::Localisation& loc = config->estimator.localisation;
  loc.enabled = true;
  if (!loc.sub_models.empty()) {
    return;
  }
  const core::SubModelIndex base = model.bodies()[0].submodel;
  for (std::size_t s = 0; s < model.submodels().size(); ++s) {
    if (static_cast<core::SubModelIndex>(s) != base) {
      loc.sub_models.push_back(model.submodels()[s].name);
      loc.sub_models_where.push_back(loc.where);
    }
  }
}

std::string DescribeLocalisation(const core::Model& model,
                                 const core::LocalisationOptions& options) {
  std::ostringstream out;
  out << "contact localisation on sub-models";
  for (const std::string& name : options.sub_models) {
    out << ' ' << name;
  }
  out << " (min force " << options.min_force << " N, |m.f|/|f| <= "
      << options.consistency_tolerance << " N m)";
  if (!options.surfaces) {
    return out.str();
  }
  const core::LinkSurfaces& surfaces = *options.surfaces;
  std::vector<std::string> without;
  for (const std::string& name : options.sub_models) {
    const auto it = std::find_if(model.submodels().begin(), model.submodels().end(),
                                 [&](const core::SubModel& sm) { return sm.name == name; });
    if (it == model.submodels().end()) {
      continue;
    }
    for (core::FrameIndex f : it->frames) {
      const auto i = static_cast<std::size_t>(f);
      if (i < surfaces.surface_of_frame.size() && surfaces.surface_of_frame[i] < 0) {
        without.push_back(model.frames()[i].name);
      }
    }
  }
  out << "; " << without.size() << " links there have no collision geometry and are never "
      << "candidates";
  if (!without.empty()) {
    out << ':';
    for (const std::string& name : without) {
      out << ' ' << name;
    }
  }
  return out.str();
}

}  // namespace wbe::service
