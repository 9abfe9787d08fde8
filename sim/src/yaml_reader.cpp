#include "yaml_reader.hpp"

#include <charconv>
#include <cmath>
#include <set>

namespace wbe::sim {

namespace {

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

}  // namespace

YAML::Node YamlReader::Parse(const std::string& text) const {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file_ + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::string YamlReader::Where(const YAML::Node& node) const {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) {
    return file_;
  }
  return file_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

void YamlReader::Fail(const YAML::Node& node, const std::string& path,
                      const std::string& message) const {
  throw ConfigError(Where(node) + ": key '" + path + "': " + message);
}

void YamlReader::ExpectMap(const YAML::Node& node, const std::string& path) const {
  if (!node.IsMap()) {
    Fail(node, path, "expected a mapping, got " + Describe(node));
  }
}

void YamlReader::ExpectSequence(const YAML::Node& node, const std::string& path) const {
  if (!node.IsSequence()) {
    Fail(node, path, "expected a list, got " + Describe(node));
  }
}

void YamlReader::ForEach(
    const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed,
    const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& visit)
    const {
  ExpectMap(map, path);
  std::set<std::string> seen;
  for (const auto& item : map) {
    const std::string key = item.first.as<std::string>();
    const std::string key_path = path.empty() ? key : path + "." + key;
    if (allowed.size() > 0) {
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || key == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!known) {
        Fail(item.first, key_path, "unknown key '" + key + "' (expected one of: " + list + ")");
      }
    }
    if (!seen.insert(key).second) {
      Fail(item.first, key_path, "duplicate key '" + key + "'");
    }
    visit(key, item.second, key_path);
  }
}

double YamlReader::Double(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) {
    Fail(node, path, "expected a number, got " + Describe(node));
  }
  const std::string& s = node.Scalar();
  double value = 0.0;
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  if (!s.empty() && *begin == '+') {
    ++begin;
  }
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    Fail(node, path, "expected a finite number, got '" + s + "'");
  }
  return value;
}

double YamlReader::Positive(const YAML::Node& node, const std::string& path,
                            bool allow_zero) const {
  const double value = Double(node, path);
  if (value < 0.0 || (!allow_zero && value == 0.0)) {
    Fail(node, path,
         std::string("must be ") + (allow_zero ? ">= 0" : "> 0") + ", got " + node.Scalar());
  }
  return value;
}

int YamlReader::Int(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) {
    Fail(node, path, "expected an integer, got " + Describe(node));
  }
  const std::string& s = node.Scalar();
  int value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size()) {
    Fail(node, path, "expected an integer, got '" + s + "'");
  }
  return value;
}

bool YamlReader::Bool(const YAML::Node& node, const std::string& path) const {
  if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "true") {
      return true;
    }
    if (s == "false") {
      return false;
    }
  }
  Fail(node, path, "expected true or false, got " + Describe(node));
}

std::string YamlReader::String(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) {
    Fail(node, path, "expected a name, got " + Describe(node));
  }
  return node.Scalar();
}

std::vector<std::string> YamlReader::Strings(const YAML::Node& node,
                                             const std::string& path) const {
  ExpectSequence(node, path);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    out.push_back(String(node[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::vector<double> YamlReader::Doubles(const YAML::Node& node, const std::string& path,
                                        int expected_size) const {
  ExpectSequence(node, path);
  if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size) {
    Fail(node, path,
         "expected " + std::to_string(expected_size) + " numbers, got " +
             std::to_string(node.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    out.push_back(Double(node[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

core::Vec3 YamlReader::Vector3(const YAML::Node& node, const std::string& path) const {
  const auto v = Doubles(node, path, 3);
  return {v[0], v[1], v[2]};
}

}  // namespace wbe::sim
