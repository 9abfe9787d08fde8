#pragma once
// Internal: URDF text -> validated XML index (line numbers, sensors) and the urdfdom model.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <urdf_model/model.h>
#include <urdf_model/types.h>

#include "wbe/core/model.hpp"

namespace wbe::core::detail {

struct FtSensorXml {
  std::string name;
  int line = 0;
  std::string joint;
  FtFrameKind frame = FtFrameKind::kChild;
  FtDirection direction = FtDirection::kChildToParent;
  Transform origin;
};

struct UrdfXmlIndex {
  std::map<std::string, int, std::less<>> link_line;
  std::map<std::string, int, std::less<>> joint_line;
  std::vector<FtSensorXml> ft_sensors;  // in document order
};

/// Parses `xml` with TinyXML and checks structure: the <robot> root, names present and unique,
/// joints referencing existing links, a single tree (one root, no link with two parents, no
/// loop), and the <sensor type="force_torque"> elements. Throws ModelError "source:line: ...".
UrdfXmlIndex IndexUrdfXml(const std::string& xml, const std::string& source);

/// urdfdom's parse; errors it logs are captured into the ModelError's text.
std::shared_ptr<urdf::ModelInterface> ParseUrdfdom(const std::string& xml, const std::string& source);

/// "source:line: " or "source: " when the line is unknown.
std::string Where(const std::string& source, int line);

}  // namespace wbe::core::detail
