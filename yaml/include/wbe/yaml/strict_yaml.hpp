#pragma once
/// The strict YAML dialect of every wbe configuration file (docs/config.md, "The YAML rules").
/// One reader, one error type (ConfigError), one message format:
///   file:line:col: key.path: message
/// Rules: an unknown key is an error that lists the known ones; a repeated key is an error; a
/// number is a plain scalar (a quoted '1.5' is a string, not a number), finite (.inf and .nan
/// are errors) and in range of a double; an integer has no fraction or exponent; a boolean is
/// a plain true or false; a string is a non-empty scalar (quoted or not); a file holds one
/// document.
///
/// Everything here is setup code: it allocates and throws ConfigError.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "wbe/yaml/config_error.hpp"

namespace wbe::yaml {

/// "null", "'text'", "a list" or "a mapping": what a node is, for messages.
std::string DescribeNode(const YAML::Node& node);
/// "a, b, c".
std::string Join(const std::vector<std::string>& items, std::string_view separator = ", ");

/// Walks the documents of one file, naming it in every message.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[nodiscard]] const std::string& file() const { return file_; }

  /// Parses text holding at most one document; a syntax error or a second document is a
  /// ConfigError with the position. An empty text gives a null node.
  [[nodiscard]] YAML::Node Parse(std::string_view text) const;

  /// Where `node` was written, with its key path.
  [[nodiscard]] Location Where(const YAML::Node& node, const std::string& key) const;
  /// Where(node, key).Describe(): "file:line:col: key".
  [[nodiscard]] std::string Describe(const YAML::Node& node, const std::string& key) const;
  /// Throws ConfigError("file:line:col: key: message").
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key,
                         const std::string& message) const;

  void ExpectMap(const YAML::Node& node, const std::string& path) const;
  void ExpectSequence(const YAML::Node& node, const std::string& path) const;

  using Visit = std::function<void(const std::string& key, const YAML::Node& value,
                                   const std::string& key_path)>;
  /// Visits each key of a mapping in file order with its key path ("path.key"). A key that is
  /// not a plain scalar, a repeated key, or a key outside `allowed` (unless `allowed` is empty:
  /// any key) is an error at the key's position; the unknown-key message lists `allowed`.
  void ForEachKey(const YAML::Node& map, const std::string& path,
                  const std::vector<std::string>& allowed, const Visit& visit) const;
  void ForEachKey(const YAML::Node& map, const std::string& path,
                  std::initializer_list<const char*> allowed, const Visit& visit) const;
  /// Where the key being visited by ForEachKey was written (valid inside `visit`, before a
  /// nested ForEachKey).
  [[nodiscard]] Location KeyWhere(const std::string& path) const;

  /// A non-empty scalar.
  [[nodiscard]] std::string String(const YAML::Node& node, const std::string& path) const;
  /// A list of strings (each non-empty).
  [[nodiscard]] std::vector<std::string> Strings(const YAML::Node& node,
                                                 const std::string& path) const;
  /// A list of distinct non-empty names, with where each was written.
  void Names(const YAML::Node& node, const std::string& path, std::vector<std::string>* names,
             std::vector<Location>* where) const;
  /// A plain, finite number.
  [[nodiscard]] double Number(const YAML::Node& node, const std::string& path) const;
  /// A number > minimum (strict) or >= minimum.
  [[nodiscard]] double NumberAtLeast(const YAML::Node& node, const std::string& path,
                                     double minimum, bool strict) const;
  /// A number > 0 (>= 0 with allow_zero).
  [[nodiscard]] double Positive(const YAML::Node& node, const std::string& path,
                                bool allow_zero = false) const {
    return NumberAtLeast(node, path, 0.0, !allow_zero);
  }
  /// A plain integer in [minimum, maximum].
  [[nodiscard]] int Integer(const YAML::Node& node, const std::string& path, int minimum,
                            int maximum) const;
  /// A plain true or false.
  [[nodiscard]] bool Bool(const YAML::Node& node, const std::string& path) const;
  /// A list of numbers; expected_size >= 0 fixes its length.
  [[nodiscard]] std::vector<double> Numbers(const YAML::Node& node, const std::string& path,
                                            int expected_size = -1) const;

  /// A list of exactly N numbers.
  template <int N>
  [[nodiscard]] Eigen::Matrix<double, N, 1> Vector(const YAML::Node& node,
                                                   const std::string& path) const {
    const std::vector<double> values = Numbers(node, path, N);
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      out[i] = values[static_cast<std::size_t>(i)];
    }
    return out;
  }

  /// R rows of C numbers.
  template <int R, int C>
  [[nodiscard]] Eigen::Matrix<double, R, C> Matrix(const YAML::Node& node,
                                                   const std::string& path) const {
    ExpectSequence(node, path);
    if (node.size() != static_cast<std::size_t>(R)) {
      Fail(node, path,
           "expected " + std::to_string(R) + " rows of " + std::to_string(C) + " numbers, got " +
               std::to_string(node.size()) + " rows");
    }
    Eigen::Matrix<double, R, C> out;
    for (int r = 0; r < R; ++r) {
      out.row(r) =
          Vector<C>(node[static_cast<std::size_t>(r)], path + "[" + std::to_string(r) + "]")
              .transpose();
    }
    return out;
  }

 private:
  std::string file_;
  mutable YAML::Node current_key_;
};

/// Setup: the whole of a file as text; ConfigError "file: cannot open the <what>" when it
/// cannot be read (what: e.g. "configuration file", "scenario file").
std::string ReadFile(const std::string& file, std::string_view what);

}  // namespace wbe::yaml
