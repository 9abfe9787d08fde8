#pragma once
/// A strict, event-based JSON reader for one replay line (RFC 8259: no NaN, no comments, no
/// trailing commas, UTF-8 checked, one value and nothing after it). It calls the handler like a
/// SAX parser and builds nothing, so a line costs no allocation once the key buffer has grown.
/// Numbers are read with std::from_chars (correctly rounded, locale-free). It exists because
/// nlohmann's lexer, which records every token for its error messages, took about 60 % of the
/// replay's time (docs/replay.md, "Performance").
///
/// Handler interface (each returns false to stop):
///   bool Null(); bool Boolean(bool); bool Number(double); bool String(const std::string&);
///   bool Key(const std::string&); bool StartObject(); bool EndObject(); bool StartArray();
///   bool EndArray();
///   void SyntaxError(std::size_t column, std::string message);  // column: 1-based byte

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

namespace wbe::service {

template <class Handler>
class JsonLineReader {
 public:
  JsonLineReader(std::string_view text, Handler* handler, std::string* buffer)
      : s_(text), h_(*handler), buf_(*buffer) {}

  /// Reads the whole line: one value, white space around it. False on a syntax error (reported
  /// through Handler::SyntaxError) or when the handler stopped.
  bool Read() {
    SkipSpace();
    if (i_ >= s_.size()) {
      return Error(i_, "an empty line (expected a JSON object)");
    }
    if (!Value(0)) {
      return false;
    }
    SkipSpace();
    if (i_ < s_.size()) {
      return Error(i_, "unexpected text after the JSON value");
    }
    return true;
  }

 private:
  static constexpr int kMaxDepth = 64;

  bool Error(std::size_t at, std::string message) {
    if (!stopped_) {
      h_.SyntaxError(at + 1, std::move(message));
    }
    stopped_ = true;
    return false;
  }

  /// Stops when the handler says so (it has recorded its own reason).
  bool Check(bool ok) {
    if (!ok) {
      stopped_ = true;
    }
    return ok;
  }

  void SkipSpace() {
    while (i_ < s_.size() &&
           (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) {
      ++i_;
    }
  }

  [[nodiscard]] bool StartsWith(std::size_t at, std::string_view word) const {
    return s_.substr(at, word.size()) == word;
  }

  bool Value(int depth) {
    if (depth > kMaxDepth) {
      return Error(i_, "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    if (i_ >= s_.size()) {
      return Error(i_, "unexpected end of line (expected a value)");
    }
    const char c = s_[i_];
    switch (c) {
      case '{':
        return Object(depth);
      case '[':
        return Array(depth);
      case '"':
        if (!ReadString()) {
          return false;
        }
        return Check(h_.String(buf_));
      case 't':
        return Literal("true") && Check(h_.Boolean(true));
      case 'f':
        return Literal("false") && Check(h_.Boolean(false));
      case 'n':
        return Literal("null") && Check(h_.Null());
      default:
        break;
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      return ReadNumber();
    }
    if (StartsWith(i_, "NaN") || StartsWith(i_, "Infinity") || StartsWith(i_, "+Infinity")) {
      return Error(i_,
                   "non-finite number: NaN and Infinity are not JSON numbers, and the format "
                   "needs finite values");
    }
    return Error(i_, std::string("expected a value, got '") + c + "'");
  }

  bool Literal(std::string_view word) {
    if (!StartsWith(i_, word)) {
      return Error(i_, "invalid literal (expected " + std::string(word) + ")");
    }
    i_ += word.size();
    return true;
  }

  bool Object(int depth) {
    ++i_;  // {
    if (!Check(h_.StartObject())) {
      return false;
    }
    SkipSpace();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      return Check(h_.EndObject());
    }
    while (true) {
      SkipSpace();
      if (i_ >= s_.size() || s_[i_] != '"') {
        return Error(i_, i_ >= s_.size() ? "unexpected end of line (expected a key)"
                                         : "expected a key (a string in double quotes)");
      }
      if (!ReadString() || !Check(h_.Key(buf_))) {
        return false;
      }
      SkipSpace();
      if (i_ >= s_.size() || s_[i_] != ':') {
        return Error(i_, "expected ':' after the key");
      }
      ++i_;
      SkipSpace();
      if (!Value(depth + 1)) {
        return false;
      }
      SkipSpace();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return Check(h_.EndObject());
      }
      return Error(i_, i_ >= s_.size() ? "unexpected end of line (expected ',' or '}')"
                                       : "expected ',' or '}' after an object member");
    }
  }

  bool Array(int depth) {
    ++i_;  // [
    if (!Check(h_.StartArray())) {
      return false;
    }
    SkipSpace();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      return Check(h_.EndArray());
    }
    while (true) {
      SkipSpace();
      if (!Value(depth + 1)) {
        return false;
      }
      SkipSpace();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return Check(h_.EndArray());
      }
      return Error(i_, i_ >= s_.size() ? "unexpected end of line (expected ',' or ']')"
                                       : "expected ',' or ']' after a list element");
    }
  }

  bool ReadNumber() {
    const std::size_t start = i_;
    std::size_t k = i_;
    const auto digit = [&](std::size_t at) {
      return at < s_.size() && s_[at] >= '0' && s_[at] <= '9';
    };
    if (s_[k] == '-') {
      ++k;
      if (StartsWith(k, "Infinity")) {
        return Error(start,
                     "non-finite number: NaN and Infinity are not JSON numbers, and the format "
                     "needs finite values");
      }
    }
    if (!digit(k)) {
      return Error(k, "invalid number (expected a digit)");
    }
    if (s_[k] == '0') {
      ++k;
      if (digit(k)) {
        return Error(k, "invalid number (a leading zero)");
      }
    } else {
      while (digit(k)) {
        ++k;
      }
    }
    if (k < s_.size() && s_[k] == '.') {
      ++k;
      if (!digit(k)) {
        return Error(k, "invalid number (expected a digit after '.')");
      }
      while (digit(k)) {
        ++k;
      }
    }
    if (k < s_.size() && (s_[k] == 'e' || s_[k] == 'E')) {
      ++k;
      if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) {
        ++k;
      }
      if (!digit(k)) {
        return Error(k, "invalid number (expected a digit in the exponent)");
      }
      while (digit(k)) {
        ++k;
      }
    }
    double value = 0.0;
    const char* first = s_.data() + start;
    const char* last = s_.data() + k;
    const auto [end, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range) {
      // Overflow or underflow: strtod tells them apart (inf, or a tiny/zero value).
      char text[512];
      const std::size_t n = std::min<std::size_t>(k - start, sizeof(text) - 1);
      std::memcpy(text, first, n);
      text[n] = '\0';
      value = std::strtod(text, nullptr);
      if (std::isinf(value) || k - start >= sizeof(text)) {
        return Error(start, "non-finite number '" + std::string(first, std::min<std::size_t>(
                                                                            k - start, 40)) +
                                "': it overflows a double");
      }
    } else if (ec != std::errc() || end != last) {
      return Error(start, "invalid number");
    }
    i_ = k;
    return Check(h_.Number(value));
  }

  static int Hex(char c) {
    if (c >= '0' && c <= '9') {
      return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
      return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
      return c - 'A' + 10;
    }
    return -1;
  }

  bool Hex4(std::size_t at, unsigned* out) {
    if (at + 4 > s_.size()) {
      return false;
    }
    unsigned value = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const int d = Hex(s_[at + k]);
      if (d < 0) {
        return false;
      }
      value = (value << 4U) | static_cast<unsigned>(d);
    }
    *out = value;
    return true;
  }

  void AppendUtf8(unsigned cp) {
    if (cp < 0x80) {
      buf_ += static_cast<char>(cp);
    } else if (cp < 0x800) {
      buf_ += static_cast<char>(0xC0 | (cp >> 6U));
      buf_ += static_cast<char>(0x80 | (cp & 0x3FU));
    } else if (cp < 0x10000) {
      buf_ += static_cast<char>(0xE0 | (cp >> 12U));
      buf_ += static_cast<char>(0x80 | ((cp >> 6U) & 0x3FU));
      buf_ += static_cast<char>(0x80 | (cp & 0x3FU));
    } else {
      buf_ += static_cast<char>(0xF0 | (cp >> 18U));
      buf_ += static_cast<char>(0x80 | ((cp >> 12U) & 0x3FU));
      buf_ += static_cast<char>(0x80 | ((cp >> 6U) & 0x3FU));
      buf_ += static_cast<char>(0x80 | (cp & 0x3FU));
    }
  }

  /// Length of a valid UTF-8 sequence (2..4 bytes) at `at`, 0 if invalid.
  [[nodiscard]] std::size_t Utf8Length(std::size_t at) const {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s_[k]); };
    const unsigned char c = byte(at);
    std::size_t n = 0;
    unsigned cp = 0;
    unsigned min = 0;
    if (c >= 0xC2 && c <= 0xDF) {
      n = 2, cp = c & 0x1FU, min = 0x80;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 3, cp = c & 0x0FU, min = 0x800;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 4, cp = c & 0x07U, min = 0x10000;
    } else {
      return 0;
    }
    if (at + n > s_.size()) {
      return 0;
    }
    for (std::size_t k = 1; k < n; ++k) {
      if ((byte(at + k) & 0xC0U) != 0x80U) {
        return 0;
      }
      cp = (cp << 6U) | (byte(at + k) & 0x3FU);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      return 0;
    }
    return n;
  }

  /// Reads a string literal at i_ (on the opening quote) into buf_.
  bool ReadString() {
    const std::size_t open = i_;
    ++i_;
    buf_.clear();
    while (true) {
      // Copy the plain run in one go.
      std::size_t k = i_;
      while (k < s_.size()) {
        const auto c = static_cast<unsigned char>(s_[k]);
        if (c == '"' || c == '\\' || c < 0x20 || c >= 0x80) {
          break;
        }
        ++k;
      }
      buf_.append(s_.data() + i_, k - i_);
      i_ = k;
      if (i_ >= s_.size()) {
        return Error(open, "unterminated string");
      }
      const auto c = static_cast<unsigned char>(s_[i_]);
      if (c == '"') {
        ++i_;
        return true;
      }
      if (c < 0x20) {
        return Error(i_, "a control character in a string (escape it)");
      }
      if (c >= 0x80) {
        const std::size_t n = Utf8Length(i_);
        if (n == 0) {
          return Error(i_, "invalid UTF-8 in a string");
        }
        buf_.append(s_.data() + i_, n);
        i_ += n;
        continue;
      }
      // A backslash escape.
      if (i_ + 1 >= s_.size()) {
        return Error(open, "unterminated string");
      }
      const char e = s_[i_ + 1];
      i_ += 2;
      switch (e) {
        case '"':
          buf_ += '"';
          break;
        case '\\':
          buf_ += '\\';
          break;
        case '/':
          buf_ += '/';
          break;
        case 'b':
          buf_ += '\b';
          break;
        case 'f':
          buf_ += '\f';
          break;
        case 'n':
          buf_ += '\n';
          break;
        case 'r':
          buf_ += '\r';
          break;
        case 't':
          buf_ += '\t';
          break;
        case 'u': {
          unsigned cp = 0;
          if (!Hex4(i_, &cp)) {
            return Error(i_ - 2, "invalid \\u escape (expected 4 hex digits)");
          }
          i_ += 4;
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            unsigned low = 0;
            if (!StartsWith(i_, "\\u") || !Hex4(i_ + 2, &low) || low < 0xDC00 || low > 0xDFFF) {
              return Error(i_ - 6, "invalid \\u escape (a lone surrogate)");
            }
            i_ += 6;
            cp = 0x10000 + ((cp - 0xD800) << 10U) + (low - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            return Error(i_ - 6, "invalid \\u escape (a lone surrogate)");
          }
          AppendUtf8(cp);
          break;
        }
        default:
          return Error(i_ - 2, std::string("invalid escape '\\") + e + "'");
      }
    }
  }

  std::string_view s_;
  Handler& h_;
  std::string& buf_;
  std::size_t i_ = 0;
  bool stopped_ = false;
};

}  // namespace wbe::service
