#pragma once
/// The replay's JSON line reader on simdjson (docs/replay.md, "Performance"): simdjson's DOM
/// parser validates a line at SIMD speed, and a walk over its tape calls the handler with the
/// same events, in the same order, as JsonLineReader (service/replay_json.hpp). JsonLineReader
/// stays the reference: every line simdjson rejects, and the few that simdjson reads differently
/// (see Screen), are read by it, so errors keep their columns and messages word for word.
///
/// The handler interface is JsonLineReader's. Setup: the constructor allocates; a line then
/// costs no allocation once the buffers have grown to the longest line seen.

#include <simdjson.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "service/replay_json.hpp"

namespace wbe::service {

template <class Handler>
class FastJsonLineReader {
 public:
  /// Setup: sizes the parser for lines of `expected_line_bytes` (it grows for longer ones).
  explicit FastJsonLineReader(std::size_t expected_line_bytes = 1U << 16U) {
    // The depth bound holds when the parser grows for a longer line (ensure_capacity keeps it).
    if (parser_.allocate(expected_line_bytes, kMaxContainerDepth) != simdjson::SUCCESS) {
      throw std::bad_alloc();
    }
    padded_.resize(expected_line_bytes + simdjson::SIMDJSON_PADDING);
  }

  /// Cycle: reads one line into `handler`. Returns what JsonLineReader::Read would: false on a
  /// syntax error (reported through Handler::SyntaxError) or when the handler stopped.
  bool Read(std::string_view line, Handler* handler, std::string* buffer) {
    used_fallback_ = true;
    if (line.size() + simdjson::SIMDJSON_PADDING > padded_.size()) {
      padded_.resize(line.size() + simdjson::SIMDJSON_PADDING);
    }
    std::memcpy(padded_.data(), line.data(), line.size());
    std::memset(padded_.data() + line.size(), 0, simdjson::SIMDJSON_PADDING);
    simdjson::dom::element root;
    if (!Screen(line) ||
        parser_.parse(padded_.data(), line.size(), false).get(root) != simdjson::SUCCESS) {
      return JsonLineReader<Handler>(line, handler, buffer).Read();
    }
    used_fallback_ = false;
    return Walk(root, handler, buffer);
  }

  /// Whether the last Read went to JsonLineReader (for tests).
  [[nodiscard]] bool used_fallback() const { return used_fallback_; }

 private:
  /// JsonLineReader's nesting bound, in containers: deeper lines fail in simdjson and fall back,
  /// so that the reference reports them.
  static constexpr std::size_t kMaxContainerDepth = 64;

  /// False for the lines simdjson must not read, because its reading could differ from
  /// JsonLineReader's: a line that does not start with '{' (a byte-order mark, white space,
  /// a non-object: all rejected by the format anyway), any backslash (escapes, where the two
  /// could differ on lone surrogates), and the integer -0 (simdjson reads it as +0).
  /// The padding is zeros, so looking two bytes past a '-' is safe.
  [[nodiscard]] bool Screen(std::string_view line) const {
    if (line.empty() || line.front() != '{') {
      return false;
    }
    if (std::memchr(line.data(), '\\', line.size()) != nullptr) {
      return false;
    }
    const char* p = padded_.data();
    const char* const end = p + line.size();
    while ((p = static_cast<const char*>(std::memchr(p, '-', static_cast<std::size_t>(end - p)))) !=
           nullptr) {
      if (p[1] == '0' && p[2] != '.' && p[2] != 'e' && p[2] != 'E') {
        return false;
      }
      ++p;
    }
    return true;
  }

  static bool Walk(simdjson::dom::element value, Handler* h, std::string* buffer) {
    switch (value.type()) {
      case simdjson::dom::element_type::OBJECT: {
        if (!h->StartObject()) {
          return false;
        }
        simdjson::dom::object object;
        if (value.get(object) != simdjson::SUCCESS) {
          return false;  // cannot happen: the type was checked
        }
        for (const simdjson::dom::key_value_pair field : object) {
          buffer->assign(field.key.data(), field.key.size());
          if (!h->Key(*buffer) || !Walk(field.value, h, buffer)) {
            return false;
          }
        }
        return h->EndObject();
      }
      case simdjson::dom::element_type::ARRAY: {
        if (!h->StartArray()) {
          return false;
        }
        simdjson::dom::array array;
        if (value.get(array) != simdjson::SUCCESS) {
          return false;
        }
        for (const simdjson::dom::element item : array) {
          if (!Walk(item, h, buffer)) {
            return false;
          }
        }
        return h->EndArray();
      }
      case simdjson::dom::element_type::DOUBLE: {
        double number = 0.0;
        if (value.get(number) != simdjson::SUCCESS) {
          return false;
        }
        return h->Number(number);
      }
      case simdjson::dom::element_type::INT64: {
        std::int64_t number = 0;
        if (value.get(number) != simdjson::SUCCESS) {
          return false;
        }
        return h->Number(static_cast<double>(number));
      }
      case simdjson::dom::element_type::UINT64: {
        std::uint64_t number = 0;
        if (value.get(number) != simdjson::SUCCESS) {
          return false;
        }
        return h->Number(static_cast<double>(number));
      }
      case simdjson::dom::element_type::STRING: {
        std::string_view text;
        if (value.get(text) != simdjson::SUCCESS) {
          return false;
        }
        buffer->assign(text.data(), text.size());
        return h->String(*buffer);
      }
      case simdjson::dom::element_type::BOOL: {
        bool flag = false;
        if (value.get(flag) != simdjson::SUCCESS) {
          return false;
        }
        return h->Boolean(flag);
      }
      case simdjson::dom::element_type::NULL_VALUE:
        return h->Null();
    }
    return false;
  }

  simdjson::dom::parser parser_;
  std::vector<char> padded_;  ///< the line, then SIMDJSON_PADDING zeros
  bool used_fallback_ = false;
};

}  // namespace wbe::service
