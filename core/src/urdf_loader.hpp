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

/// What TinyXML 2.6 (Debian's, which urdfdom parses with too) does not check and must not be
/// given: it steps over a UTF-8 sequence by its lead byte's length, so a sequence cut short at
/// the end of the text makes it read past the terminating NUL (found by the `urdf` fuzz target,
/// docs/fuzzing.md), and it stops at the first NUL byte, silently dropping the rest. Throws
/// ModelError "source:line: ... (column c)" for a byte that is not well-formed UTF-8 (RFC 3629:
/// no overlong forms, no surrogates, nothing above U+10FFFF) and for a NUL byte.
void CheckXmlText(const std::string& xml, const std::string& source);

/// CheckXmlText, then what urdfdom must not be given once the XML parses: an attribute value
/// with a '%' (other than a mesh's filename), which urdfdom passes to printf as part of the
/// format of some of its error messages. Throws ModelError "source:line: ...".
void CheckUrdfText(const std::string& xml, const std::string& source);

/// Parses `xml` with TinyXML (after CheckUrdfText's checks) and checks structure: the <robot> root, names present and unique,
/// joints referencing existing links, a single tree (one root, no link with two parents, no
/// loop), and the <sensor type="force_torque"> elements. Throws ModelError "source:line: ...".
UrdfXmlIndex IndexUrdfXml(const std::string& xml, const std::string& source);

/// urdfdom's parse; errors it logs are captured into the ModelError's text.
std::shared_ptr<urdf::ModelInterface> ParseUrdfdom(const std::string& xml, const std::string& source);

/// "source:line: " or "source: " when the line is unknown.
std::string Where(const std::string& source, int line);

}  // namespace wbe::core::detail
