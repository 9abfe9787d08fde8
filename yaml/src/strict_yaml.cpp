#include "wbe/yaml/strict_yaml.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include <yaml-cpp/eventhandler.h>

namespace wbe::yaml {

namespace {

/// A scalar written in quotes carries the non-specific tag "!" in yaml-cpp.
bool IsQuoted(const YAML::Node& node) { return node.Tag() == "!"; }

bool IsInfOrNan(std::string_view text) {
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
    text.remove_prefix(1);
  }
  return text == ".inf" || text == ".Inf" || text == ".INF" || text == ".nan" ||
         text == ".NaN" || text == ".NAN";
}

}  // namespace

std::string Location::Describe() const {
  std::string out = file;
  if (line > 0) {
    out += ":" + std::to_string(line) + ":" + std::to_string(column);
  }
  if (!key.empty()) {
    out += ": " + key;
    if (line <= 0 && defaulted) {
      out += " (default)";
    }
  }
  return out;
}

std::string DescribeNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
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

std::string Join(const std::vector<std::string>& items, std::string_view separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) {
      out += separator;
    }
    out += items[i];
  }
  return out;
}

namespace {

/// Where each document of a stream starts (the parser's events, nothing built).
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { marks.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  std::vector<YAML::Mark> marks;
};

}  // namespace

YAML::Node Reader::Parse(std::string_view text) const {
  const std::string owned(text);
  const auto syntax = [&](const YAML::Mark& mark, const std::string& what) {
    return ConfigError(file_ + ":" + std::to_string(mark.line + 1) + ":" +
                       std::to_string(mark.column + 1) + ": YAML syntax error: " + what);
  };
  YAML::Node root;
  try {
    // One document per file. yaml-cpp tells documents apart only through its parser, and its
    // LoadAll loops forever on a stream where a document is handled without the parser moving
    // on (a lone ",": found by tests/fuzz). So: at most two documents are looked at, a second
    // one starting where the first did is that stuck parser, and the first is then loaded.
    std::istringstream in(owned);
    YAML::Parser parser(in);
    DocumentStarts starts;
    while (starts.marks.size() < 2 && parser.HandleNextDocument(starts)) {
    }
    if (starts.marks.size() == 2) {
      if (starts.marks[1].pos == starts.marks[0].pos) {
        throw syntax(starts.marks[1], "cannot parse past this point (a ',' outside a flow "
                                      "collection?)");
      }
      throw syntax(starts.marks[1], "a configuration file holds one YAML document, and a "
                                    "second one starts here");
    }
    root = YAML::Load(owned);
  } catch (const YAML::ParserException& e) {
    throw syntax(e.mark, e.msg);
  }
  return root;
}

Location Reader::Where(const YAML::Node& node, const std::string& key) const {
  Location where;
  where.file = file_;
  where.key = key;
  const YAML::Mark mark = node.Mark();
  if (!mark.is_null()) {
    where.line = mark.line + 1;
    where.column = mark.column + 1;
  }
  return where;
}

std::string Reader::Describe(const YAML::Node& node, const std::string& key) const {
  return Where(node, key).Describe();
}

void Reader::Fail(const YAML::Node& node, const std::string& key,
                  const std::string& message) const {
  throw ConfigError(Describe(node, key) + ": " + message);
}

void Reader::ExpectMap(const YAML::Node& node, const std::string& path) const {
  if (!node.IsMap()) {
    Fail(node, path, "expected a mapping, got " + DescribeNode(node));
  }
}

void Reader::ExpectSequence(const YAML::Node& node, const std::string& path) const {
  if (!node.IsSequence()) {
    Fail(node, path, "expected a list, got " + DescribeNode(node));
  }
}

void Reader::ForEachKey(const YAML::Node& map, const std::string& path,
                        const std::vector<std::string>& allowed, const Visit& visit) const {
  ExpectMap(map, path);
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node key_node = it->first;
    if (!key_node.IsScalar()) {
      Fail(key_node, path, "a key must be a plain name, got " + DescribeNode(key_node));
    }
    const std::string key = key_node.Scalar();
    const std::string child_path = path.empty() ? key : path + "." + key;
    if (!seen.insert(key).second) {
      Fail(key_node, child_path, "duplicate key '" + key + "'");
    }
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      Fail(key_node, child_path,
           "unknown key '" + key + "'" + (path.empty() ? "" : " in " + path) +
               " (allowed: " + Join(allowed) + ")");
    }
    current_key_.reset(key_node);  // rebind (operator= would assign through)
    visit(key, it->second, child_path);
  }
}

void Reader::ForEachKey(const YAML::Node& map, const std::string& path,
                        std::initializer_list<const char*> allowed, const Visit& visit) const {
  ForEachKey(map, path, std::vector<std::string>(allowed.begin(), allowed.end()), visit);
}

Location Reader::KeyWhere(const std::string& path) const { return Where(current_key_, path); }

std::string Reader::String(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) {
    Fail(node, path, "expected a string, got " + DescribeNode(node));
  }
  if (node.Scalar().empty()) {
    Fail(node, path, "expected a non-empty string");
  }
  return node.Scalar();
}

std::vector<std::string> Reader::Strings(const YAML::Node& node, const std::string& path) const {
  ExpectSequence(node, path);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    out.push_back(String(node[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

void Reader::Names(const YAML::Node& node, const std::string& path,
                   std::vector<std::string>* names, std::vector<Location>* where) const {
  ExpectSequence(node, path);
  names->clear();
  where->clear();
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item_path = path + "[" + std::to_string(i) + "]";
    std::string name = String(node[i], item_path);
    if (std::find(names->begin(), names->end(), name) != names->end()) {
      Fail(node[i], item_path, "'" + name + "' is listed twice");
    }
    names->push_back(std::move(name));
    where->push_back(Where(node[i], item_path));
  }
}

double Reader::Number(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) {
    Fail(node, path, "expected a number, got " + DescribeNode(node));
  }
  if (IsQuoted(node)) {
    Fail(node, path, "expected a number, got the quoted string '" + node.Scalar() + "'");
  }
  std::string_view text = node.Scalar();
  if (IsInfOrNan(text)) {
    Fail(node, path, "expected a finite number, got '" + node.Scalar() + "'");
  }
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
  }
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) {
    Fail(node, path, "the number '" + node.Scalar() + "' is out of range of a double");
  }
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
    Fail(node, path, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value)) {
    Fail(node, path, "expected a finite number, got '" + node.Scalar() + "'");
  }
  return value;
}

double Reader::NumberAtLeast(const YAML::Node& node, const std::string& path, double minimum,
                             bool strict) const {
  const double value = Number(node, path);
  if (strict ? !(value > minimum) : !(value >= minimum)) {
    std::ostringstream message;
    message << "expected a number " << (strict ? "> " : ">= ") << minimum << ", got "
            << node.Scalar();
    Fail(node, path, message.str());
  }
  return value;
}

int Reader::Integer(const YAML::Node& node, const std::string& path, int minimum,
                    int maximum) const {
  if (!node.IsScalar() || IsQuoted(node)) {
    Fail(node, path, "expected an integer, got " + DescribeNode(node));
  }
  const std::string& text = node.Scalar();
  long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) {
    Fail(node, path, "expected an integer, got '" + text + "'");
  }
  if (value < minimum || value > maximum) {
    Fail(node, path,
         "expected an integer in " + std::to_string(minimum) + ".." + std::to_string(maximum) +
             ", got " + text);
  }
  return static_cast<int>(value);
}

bool Reader::Bool(const YAML::Node& node, const std::string& path) const {
  if (node.IsScalar() && !IsQuoted(node)) {
    if (node.Scalar() == "true") {
      return true;
    }
    if (node.Scalar() == "false") {
      return false;
    }
  }
  Fail(node, path, "expected true or false, got " + DescribeNode(node));
}

std::vector<double> Reader::Numbers(const YAML::Node& node, const std::string& path,
                                    int expected_size) const {
  ExpectSequence(node, path);
  if (expected_size >= 0 && node.size() != static_cast<std::size_t>(expected_size)) {
    Fail(node, path,
         "expected a list of " + std::to_string(expected_size) + " numbers, got " +
             std::to_string(node.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    out.push_back(Number(node[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::string ReadFile(const std::string& file, std::string_view what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw ConfigError(file + ": cannot open the " + std::string(what));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ConfigError(file + ": cannot read the " + std::string(what));
  }
  return text.str();
}

}  // namespace wbe::yaml
