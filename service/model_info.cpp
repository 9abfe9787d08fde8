#include "service/model_info.hpp"

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "service/commands.hpp"
#include "service/model_loading.hpp"
#include "service/table.hpp"

namespace wbe::service {
namespace {

using nlohmann::json;

/// How many names the text output shows per list before "... (+N more)".
constexpr std::size_t kNamesShown = 4;

bool IsPrismatic(const core::Joint& joint) { return joint.type == core::JointType::kPrismatic; }

std::string SideName(bool on_child_side) { return on_child_side ? "child" : "parent"; }

const std::string& FrameName(const core::Model& model, core::FrameIndex frame) {
  static const std::string kUnknown = "?";
  if (frame < 0 || frame >= static_cast<core::FrameIndex>(model.frames().size())) {
    return kUnknown;
  }
  return model.frames()[static_cast<std::size_t>(frame)].name;
}

std::vector<std::string> SubModelLinks(const core::Model& model, const core::SubModel& submodel) {
  std::vector<std::string> links;
  for (const core::BodyIndex body : submodel.bodies) {
    const auto& body_links = model.bodies()[static_cast<std::size_t>(body)].links;
    links.insert(links.end(), body_links.begin(), body_links.end());
  }
  return links;
}

std::vector<std::string> SubModelFrames(const core::Model& model, const core::SubModel& submodel) {
  std::vector<std::string> frames;
  frames.reserve(submodel.frames.size());
  for (const core::FrameIndex frame : submodel.frames) {
    frames.push_back(FrameName(model, frame));
  }
  return frames;
}

double SubModelMass(const core::Model& model, const core::SubModel& submodel) {
  double mass = 0.0;
  for (const core::BodyIndex body : submodel.bodies) {
    mass += model.bodies()[static_cast<std::size_t>(body)].inertia.mass;
  }
  return mass;
}

std::vector<std::string> UnselectedSensors(const core::Model& model) {
  std::vector<std::string> names;
  for (const std::string& name : model.all_sensor_names()) {
    if (!model.FindSensor(name)) {
      names.push_back(name);
    }
  }
  return names;
}

void PrintJoints(const core::Model& model, std::ostream& out) {
  out << "Joints (" << model.nq() << ")\n";
  using Align = TextTable::Align;
  TextTable table({{"idx", Align::kRight},
                   {"name"},
                   {"type"},
                   {"lower", Align::kRight},
                   {"upper", Align::kRight},
                   {"velocity", Align::kRight},
                   {"effort", Align::kRight}});
  bool any_prismatic = false;
  for (int j = 0; j < model.nq(); ++j) {
    const core::Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    const auto limit = [&](double value) {
      return joint.has_position_limits ? FormatFixed(value, 4) : std::string("-");
    };
    const auto optional = [](double value) {
      return value > 0.0 ? FormatFixed(value, 2) : std::string("-");
    };
    table.AddRow({std::to_string(j), joint.name, std::string(core::ToString(joint.type)),
                  limit(joint.lower), limit(joint.upper), optional(joint.velocity_limit),
                  optional(joint.effort_limit)});
    any_prismatic = any_prismatic || IsPrismatic(joint);
  }
  table.Print(out);
  out << "  units: rad, rad/s, N m" << (any_prismatic ? " (prismatic joints: m, m/s, N)" : "")
      << "; '-' where the URDF gives none\n";
}

void PrintSensors(const core::Model& model, std::ostream& out) {
  const auto unselected = UnselectedSensors(model);
  out << "F/T sensors (" << model.sensors().size() << " selected of "
      << model.all_sensor_names().size() << " in the URDF)\n";
  if (!model.sensors().empty()) {
    using Align = TextTable::Align;
    TextTable table({{"idx", Align::kRight},
                     {"name"},
                     {"parent joint"},
                     {"frame"},
                     {"direction"},
                     {"sub-models parent|child"}});
    for (std::size_t s = 0; s < model.sensors().size(); ++s) {
      const core::FtSensor& sensor = model.sensors()[s];
      table.AddRow({std::to_string(s), sensor.name, sensor.joint_name,
                    FrameName(model, sensor.frame) + " (" +
                        std::string(core::ToString(sensor.frame_kind)) + ")",
                    std::string(core::ToString(sensor.direction)),
                    std::to_string(sensor.parent_side) + "|" + std::to_string(sensor.child_side)});
    }
    table.Print(out);
  }
  if (!unselected.empty()) {
    out << "  not selected (rigid): " << JoinFirst(unselected, unselected.size()) << '\n';
  }
}

void PrintSubModels(const core::Model& model, std::ostream& out) {
  out << "Sub-models (" << model.submodels().size() << ", cut at the selected sensors)\n";
  using Align = TextTable::Align;
  TextTable table({{"idx", Align::kRight},
                   {"root link"},
                   {"bodies", Align::kRight},
                   {"links", Align::kRight},
                   {"mass [kg]", Align::kRight},
                   {"bounding sensors (side)"}});
  for (std::size_t m = 0; m < model.submodels().size(); ++m) {
    const core::SubModel& submodel = model.submodels()[m];
    std::string bounds;
    for (const auto& boundary : submodel.sensors) {
      const std::string& name =
          model.sensors()[static_cast<std::size_t>(boundary.sensor)].name;
      bounds += (bounds.empty() ? "" : ", ") + name + " (" + SideName(boundary.on_child_side) + ")";
    }
    table.AddRow({std::to_string(m), submodel.name, std::to_string(submodel.bodies.size()),
                  std::to_string(SubModelLinks(model, submodel).size()),
                  FormatFixed(SubModelMass(model, submodel), 3), bounds.empty() ? "-" : bounds});
  }
  table.Print(out);
  out << "  candidate contact frames (every frame of the sub-model; --json lists all):\n";
  TextTable frames({{"idx", Align::kRight}, {"count", Align::kRight}, {"frames"}});
  for (std::size_t m = 0; m < model.submodels().size(); ++m) {
    const auto names = SubModelFrames(model, model.submodels()[m]);
    frames.AddRow({std::to_string(m), std::to_string(names.size()), JoinFirst(names, kNamesShown)});
  }
  frames.Print(out, "    ");
}

}  // namespace

json ModelInfoJson(const core::Model& model) {
  json joints = json::array();
  for (int j = 0; j < model.nq(); ++j) {
    const core::Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    json entry = {
        {"index", j},
        {"name", joint.name},
        {"type", core::ToString(joint.type)},
        {"parent_link", joint.parent_link},
        {"child_link", joint.child_link},
        {"axis", {joint.axis_urdf.x(), joint.axis_urdf.y(), joint.axis_urdf.z()}},
        {"lower", nullptr},
        {"upper", nullptr},
        {"velocity_limit", joint.velocity_limit},
        {"effort_limit", joint.effort_limit},
        {"units", IsPrismatic(joint) ? json{{"position", "m"}, {"velocity", "m/s"},
                                            {"effort", "N"}}
                                     : json{{"position", "rad"}, {"velocity", "rad/s"},
                                            {"effort", "N m"}}},
    };
    if (joint.has_position_limits) {
      entry["lower"] = joint.lower;
      entry["upper"] = joint.upper;
    }
    joints.push_back(std::move(entry));
  }

  json sensors = json::array();
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    const core::FtSensor& sensor = model.sensors()[s];
    sensors.push_back({
        {"index", s},
        {"name", sensor.name},
        {"joint", sensor.joint_name},
        {"parent_link", sensor.parent_link},
        {"child_link", sensor.child_link},
        {"frame", FrameName(model, sensor.frame)},
        {"frame_kind", core::ToString(sensor.frame_kind)},
        {"direction", core::ToString(sensor.direction)},
        {"parent_side_submodel", sensor.parent_side},
        {"child_side_submodel", sensor.child_side},
    });
  }

  json submodels = json::array();
  for (std::size_t m = 0; m < model.submodels().size(); ++m) {
    const core::SubModel& submodel = model.submodels()[m];
    json bodies = json::array();
    for (const core::BodyIndex body : submodel.bodies) {
      bodies.push_back(model.bodies()[static_cast<std::size_t>(body)].name);
    }
    json bounds = json::array();
    for (const auto& boundary : submodel.sensors) {
      bounds.push_back({{"sensor", model.sensors()[static_cast<std::size_t>(boundary.sensor)].name},
                        {"side", SideName(boundary.on_child_side)}});
    }
    submodels.push_back({
        {"index", m},
        {"name", submodel.name},
        {"mass_kg", SubModelMass(model, submodel)},
        {"bodies", std::move(bodies)},
        {"links", SubModelLinks(model, submodel)},
        {"sensors", std::move(bounds)},
        {"contact_frames", SubModelFrames(model, submodel)},
    });
  }

  return {
      {"robot", model.robot_name()},
      {"source", model.source()},
      {"base_link", model.base_link()},
      {"total_mass_kg", model.total_mass()},
      {"counts",
       {{"joints", model.nq()},
        {"bodies", model.nbodies()},
        {"frames", model.frames().size()},
        {"sensors", model.sensors().size()},
        {"submodels", model.submodels().size()}}},
      {"joints", std::move(joints)},
      {"sensors", std::move(sensors)},
      {"unselected_sensors", UnselectedSensors(model)},
      {"submodels", std::move(submodels)},
  };
}

void PrintModelInfo(const core::Model& model, std::ostream& out) {
  out << "Robot " << model.robot_name() << "  (" << model.source() << ")\n"
      << "  floating base " << model.base_link() << ", total mass "
      << FormatFixed(model.total_mass(), 3) << " kg, " << model.nq() << " joints, "
      << model.nbodies() << " bodies, " << model.frames().size() << " frames\n\n";
  PrintJoints(model, out);
  out << '\n';
  PrintSensors(model, out);
  out << '\n';
  PrintSubModels(model, out);
  out << "\nTotal mass " << FormatFixed(model.total_mass(), 3) << " kg\n";
}

void AddModelInfoCommand(CLI::App& app) {
  struct Options {
    ModelRequest request;
    std::vector<std::string> sensors;
    bool json = false;
  };
  auto options = std::make_shared<Options>();

  CLI::App* command = app.add_subcommand(
      "model-info", "Show a robot model: joints, F/T sensors, sub-models, total mass");
  command
      ->add_option("-m,--model", options->request.robot_or_path,
                   "robot name (searched as <robots dir>/<name>/model.urdf) or URDF file")
      ->required();
  CLI::Option* sensors_option =
      command
          ->add_option("--sensors", options->sensors,
                       "comma-separated F/T sensors to cut at (default: all; '' for none)")
          ->delimiter(',')
          ->allow_extra_args(false);
  command->add_option("--base-frame", options->request.base_frame,
                      "floating-base link (default: the URDF root)");
  command->add_flag("--json", options->json, "print one JSON object instead of text");

  command->callback([options, sensors_option] {
    if (sensors_option->count() > 0) {
      std::vector<std::string> names;
      for (const std::string& name : options->sensors) {
        if (!name.empty()) {
          names.push_back(name);
        }
      }
      options->request.sensors = std::move(names);
    }
    const core::Model model = LoadModel(options->request);
    if (options->json) {
      std::cout << ModelInfoJson(model).dump(2) << '\n';
    } else {
      PrintModelInfo(model, std::cout);
    }
    std::cout.flush();
  });
}

}  // namespace wbe::service
