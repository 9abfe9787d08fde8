#include "urdf_loader.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

namespace wbe::core::detail {
namespace {

std::string Attr(const TiXmlElement* e, const char* name) {
  const char* v = e->Attribute(name);
  return v != nullptr ? std::string(v) : std::string();
}

[[noreturn]] void Fail(const std::string& source, int line, const std::string& what) {
  throw ModelError(Where(source, line) + what);
}

Vec3 ParseTriple(const std::string& text, const std::string& source, int line,
                 const std::string& what) {
  std::istringstream in(text);
  Vec3 v = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    if (!(in >> v[i]) || !std::isfinite(v[i])) {
      Fail(source, line, what + ": expected three finite numbers, got '" + text + "'");
    }
  }
  std::string rest;
  if (in >> rest) {
    Fail(source, line, what + ": expected three numbers, got '" + text + "'");
  }
  return v;
}

FtSensorXml ParseFtSensor(const TiXmlElement* s, const std::string& source) {
  FtSensorXml out;
  out.name = Attr(s, "name");
  out.line = s->Row();
  const std::string who = "sensor '" + out.name + "'";
  if (out.name.empty()) {
    Fail(source, out.line, "<sensor type=\"force_torque\"> has no name");
  }
  const TiXmlElement* parent = s->FirstChildElement("parent");
  if (parent == nullptr || Attr(parent, "joint").empty()) {
    Fail(source, out.line, who + ": missing <parent joint=\"...\"/>");
  }
  out.joint = Attr(parent, "joint");
  if (const TiXmlElement* ft = s->FirstChildElement("force_torque"); ft != nullptr) {
    if (const TiXmlElement* f = ft->FirstChildElement("frame"); f != nullptr) {
      const std::string v = f->GetText() != nullptr ? f->GetText() : "";
      if (v == "child") {
        out.frame = FtFrameKind::kChild;
      } else if (v == "parent") {
        out.frame = FtFrameKind::kParent;
      } else if (v == "sensor") {
        out.frame = FtFrameKind::kSensor;
      } else {
        Fail(source, f->Row(), who + ": <frame> must be child, parent or sensor, got '" + v + "'");
      }
    }
    if (const TiXmlElement* d = ft->FirstChildElement("measure_direction"); d != nullptr) {
      const std::string v = d->GetText() != nullptr ? d->GetText() : "";
      if (v == "child_to_parent") {
        out.direction = FtDirection::kChildToParent;
      } else if (v == "parent_to_child") {
        out.direction = FtDirection::kParentToChild;
      } else {
        Fail(source, d->Row(),
             who + ": <measure_direction> must be child_to_parent or parent_to_child, got '" + v +
                 "'");
      }
    }
  }
  if (const TiXmlElement* o = s->FirstChildElement("origin"); o != nullptr) {
    const Vec3 xyz = o->Attribute("xyz") != nullptr
                         ? ParseTriple(Attr(o, "xyz"), source, o->Row(), who + ": <origin xyz>")
                         : Vec3::Zero();
    const Vec3 rpy = o->Attribute("rpy") != nullptr
                         ? ParseTriple(Attr(o, "rpy"), source, o->Row(), who + ": <origin rpy>")
                         : Vec3::Zero();
    out.origin = Transform::FromXyzRpy(xyz, rpy);
  }
  return out;
}

/// Collects what urdfdom logs while it parses.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) {
        text_ += "; ";
      }
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

}  // namespace

std::string Where(const std::string& source, int line) {
  return line > 0 ? source + ":" + std::to_string(line) + ": " : source + ": ";
}

void CheckXmlText(const std::string& xml, const std::string& source) {
  int line = 1;
  std::size_t line_start = 0;
  const auto fail = [&](std::size_t at, const std::string& what) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned>(
                                                   static_cast<unsigned char>(xml[at])));
    Fail(source, line,
         what + " (byte " + byte + ", column " + std::to_string(at - line_start + 1) + ")");
  };
  const std::size_t n = xml.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned b = static_cast<unsigned char>(xml[i]);
    if (b == 0) {
      fail(i, "a NUL byte: a URDF is text");
    }
    if (b < 0x80) {
      if (b == '\n') {
        ++line;
        line_start = i + 1;
      }
      ++i;
      continue;
    }
    // The sequence's length and the range of its second byte (RFC 3629, table 3-7 of Unicode).
    std::size_t length = 0;
    unsigned low = 0x80, high = 0xBF;
    if (b >= 0xC2 && b <= 0xDF) {
      length = 2;
    } else if (b >= 0xE0 && b <= 0xEF) {
      length = 3;
      low = b == 0xE0 ? 0xA0u : 0x80u;   // no overlong form
      high = b == 0xED ? 0x9Fu : 0xBFu;  // no surrogate
    } else if (b >= 0xF0 && b <= 0xF4) {
      length = 4;
      low = b == 0xF0 ? 0x90u : 0x80u;
      high = b == 0xF4 ? 0x8Fu : 0xBFu;  // nothing above U+10FFFF
    } else {
      fail(i, "not UTF-8 text: a byte that cannot start a character");
    }
    if (i + length > n) {
      fail(i, "not UTF-8 text: a character cut short by the end of the text");
    }
    for (std::size_t k = 1; k < length; ++k) {
      const unsigned c = static_cast<unsigned char>(xml[i + k]);
      const unsigned lo = k == 1 ? low : 0x80u, hi = k == 1 ? high : 0xBFu;
      if (c < lo || c > hi) {
        fail(i, "not UTF-8 text: a malformed character");
      }
    }
    i += length;
  }
}

namespace {

/// urdfdom logs some of its parse errors with the offending attribute value inside the printf
/// format (`CONSOLE_BRIDGE_logError(e.what())`), so a '%' there is a format directive: "%n"
/// wrote through a null pointer (found by the `urdf` fuzz target, docs/fuzzing.md bug 5). No
/// number, name, type or link reference of a URDF holds '%'; a mesh's filename (a URI, which
/// may be percent-encoded) may, and urdfdom never formats it.
void CheckAttributes(const TiXmlElement* element, const std::string& source) {
  for (; element != nullptr; element = element->NextSiblingElement()) {
    for (const TiXmlAttribute* a = element->FirstAttribute(); a != nullptr; a = a->Next()) {
      const std::string value = a->Value();
      if (value.find('%') != std::string::npos && std::string(a->Name()) != "filename") {
        Fail(source, element->Row(),
             std::string("<") + element->Value() + "> " + a->Name() + "=\"" + value +
                 "\": a '%' has no place in a URDF value (urdfdom would take it for a printf "
                 "directive)");
      }
    }
    CheckAttributes(element->FirstChildElement(), source);
  }
}

void ParseChecked(const std::string& xml, const std::string& source, TiXmlDocument* doc) {
  CheckXmlText(xml, source);
  doc->Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc->Error()) {
    Fail(source, doc->ErrorRow(),
         std::string("XML does not parse: ") + doc->ErrorDesc() +
             " (column " + std::to_string(doc->ErrorCol()) + ")");
  }
  CheckAttributes(doc->RootElement(), source);
}

}  // namespace

void CheckUrdfText(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  ParseChecked(xml, source, &doc);
}

UrdfXmlIndex IndexUrdfXml(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  ParseChecked(xml, source, &doc);
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    Fail(source, robot != nullptr ? robot->Row() : 0, "the root element must be <robot>");
  }

  UrdfXmlIndex index;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l != nullptr;
       l = l->NextSiblingElement("link")) {
    const std::string name = Attr(l, "name");
    if (name.empty()) {
      Fail(source, l->Row(), "<link> has no name");
    }
    if (auto [it, fresh] = index.link_line.emplace(name, l->Row()); !fresh) {
      Fail(source, l->Row(),
           "link '" + name + "' is defined twice (first at line " + std::to_string(it->second) +
               ")");
    }
  }

  struct JointXml {
    std::string name, parent, child;
    int line;
  };
  std::vector<JointXml> joints;
  std::map<std::string, std::string, std::less<>> parent_joint_of;  // child link -> joint
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    JointXml jx{Attr(j, "name"), "", "", j->Row()};
    if (jx.name.empty()) {
      Fail(source, jx.line, "<joint> has no name");
    }
    const std::string who = "joint '" + jx.name + "'";
    if (auto [it, fresh] = index.joint_line.emplace(jx.name, jx.line); !fresh) {
      Fail(source, jx.line,
           who + " is defined twice (first at line " + std::to_string(it->second) + ")");
    }
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    if (p == nullptr || Attr(p, "link").empty()) {
      Fail(source, jx.line, who + ": missing <parent link=\"...\"/>");
    }
    if (c == nullptr || Attr(c, "link").empty()) {
      Fail(source, jx.line, who + ": missing <child link=\"...\"/>");
    }
    jx.parent = Attr(p, "link");
    jx.child = Attr(c, "link");
    for (const std::string* l : {&jx.parent, &jx.child}) {
      if (!index.link_line.contains(*l)) {
        Fail(source, jx.line, who + ": link '" + *l + "' is not defined");
      }
    }
    if (jx.parent == jx.child) {
      Fail(source, jx.line, who + ": parent and child are the same link '" + jx.parent + "'");
    }
    if (auto [it, fresh] = parent_joint_of.emplace(jx.child, jx.name); !fresh) {
      Fail(source, jx.line,
           who + ": link '" + jx.child + "' is already the child of joint '" + it->second +
               "' (line " + std::to_string(index.joint_line.at(it->second)) +
               "): a URDF must be a tree (no closed chain or cycle)");
    }
    joints.push_back(jx);
  }

  std::vector<std::string> roots;
  for (const auto& [name, line] : index.link_line) {
    if (!parent_joint_of.contains(name)) {
      roots.push_back(name);
    }
  }
  if (roots.size() > 1) {
    std::string list;
    for (const auto& r : roots) {
      list += (list.empty() ? "'" : ", '") + r + "' (line " +
              std::to_string(index.link_line.at(r)) + ")";
    }
    Fail(source, index.link_line.at(roots[1]),
         "the URDF has " + std::to_string(roots.size()) + " root links: " + list +
             "; exactly one link may have no parent joint");
  }
  // With one parent per link, a link not reachable from the root lies on a cycle.
  std::set<std::string, std::less<>> reached;
  if (!roots.empty()) {
    std::map<std::string, std::vector<std::string>, std::less<>> children;
    for (const auto& j : joints) {
      children[j.parent].push_back(j.child);
    }
    std::vector<std::string> stack{roots[0]};
    while (!stack.empty()) {
      const std::string l = stack.back();
      stack.pop_back();
      reached.insert(l);
      if (auto it = children.find(l); it != children.end()) {
        stack.insert(stack.end(), it->second.begin(), it->second.end());
      }
    }
  }
  for (const auto& j : joints) {
    if (!reached.contains(j.child)) {
      Fail(source, j.line,
           "joint '" + j.name + "' (parent '" + j.parent + "', child '" + j.child +
               "') lies on a cycle: the links are not reachable from a root");
    }
  }
  if (index.link_line.empty()) {
    Fail(source, robot->Row(), "<robot> has no <link>");
  }

  std::set<std::string, std::less<>> sensor_names;
  for (const TiXmlElement* s = robot->FirstChildElement("sensor"); s != nullptr;
       s = s->NextSiblingElement("sensor")) {
    if (Attr(s, "type") != "force_torque") {
      continue;  // IMUs, accelerometers...: not used by the model
    }
    FtSensorXml ft = ParseFtSensor(s, source);
    if (!sensor_names.insert(ft.name).second) {
      Fail(source, ft.line, "sensor '" + ft.name + "' is defined twice");
    }
    if (!index.joint_line.contains(ft.joint)) {
      Fail(source, ft.line,
           "sensor '" + ft.name + "': parent joint '" + ft.joint + "' is not defined");
    }
    index.ft_sensors.push_back(std::move(ft));
  }
  return index;
}

std::shared_ptr<urdf::ModelInterface> ParseUrdfdom(const std::string& xml, const std::string& source) {
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  std::shared_ptr<urdf::ModelInterface> model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    console_bridge::restorePreviousOutputHandler();
    throw ModelError(Where(source, 0) + "urdfdom: " + e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw ModelError(Where(source, 0) + "urdfdom could not build the model: " +
                     (handler.text().empty() ? std::string("no reason given") : handler.text()));
  }
  return model;
}

}  // namespace wbe::core::detail
