// The strict JSON reader behind the replay parser (service/replay_json.hpp): RFC 8259 grammar,
// numbers, strings and escapes, and the column of each syntax error.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "service/replay_json.hpp"

namespace wbe::service {
namespace {

/// Records the events as text, e.g. "{ k:a 1 [ 2 ] }".
struct Recorder {
  std::string events;
  std::size_t column = 0;
  std::string error;
  std::vector<double> numbers;
  std::vector<std::string> strings;

  bool Null() { return Add("null"); }
  bool Boolean(bool value) { return Add(value ? "true" : "false"); }
  bool Number(double value) {
    numbers.push_back(value);
    return Add("#");
  }
  bool String(const std::string& value) {
    strings.push_back(value);
    return Add("s");
  }
  bool Key(const std::string& value) { return Add("k:" + value); }
  bool StartObject() { return Add("{"); }
  bool EndObject() { return Add("}"); }
  bool StartArray() { return Add("["); }
  bool EndArray() { return Add("]"); }
  void SyntaxError(std::size_t at, std::string message) {
    column = at;
    error = std::move(message);
  }
  bool Add(const std::string& event) {
    events += (events.empty() ? "" : " ") + event;
    return true;
  }
};

Recorder Read(const std::string& text, bool* ok = nullptr) {
  Recorder recorder;
  std::string buffer;
  JsonLineReader<Recorder> reader(text, &recorder, &buffer);
  const bool result = reader.Read();
  if (ok != nullptr) {
    *ok = result;
  }
  return recorder;
}

TEST(JsonReader, ReadsValuesInOrder) {
  bool ok = false;
  const Recorder r = Read(R"( {"a": [1, -2.5e3, true, false, null], "b": {}, "c": []} )", &ok);
  EXPECT_TRUE(ok) << r.error;
  EXPECT_EQ(r.events, "{ k:a [ # # true false null ] k:b { } k:c [ ] }");
  EXPECT_EQ(r.numbers, (std::vector<double>{1.0, -2500.0}));
}

TEST(JsonReader, NumbersAreCorrectlyRounded) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-1000, 1000);
  for (int i = 0; i < 2000; ++i) {
    const double value = std::ldexp(mantissa(rng), exponent(rng));
    const std::string text = nlohmann::json(value).dump();
    const Recorder r = Read(text);
    ASSERT_EQ(r.numbers.size(), 1U) << text << ": " << r.error;
    EXPECT_EQ(r.numbers[0], value) << text;
  }
  EXPECT_EQ(Read("0").numbers.at(0), 0.0);
  EXPECT_TRUE(std::signbit(Read("-0").numbers.at(0)));
  EXPECT_EQ(Read("99999999999999999999999").numbers.at(0), 1e23);
  // Underflow reads as zero (or a subnormal), not an error.
  EXPECT_EQ(Read("1.5e-400").numbers.at(0), 0.0);
  EXPECT_EQ(Read("4.9406564584124654e-324").numbers.at(0),
            std::numeric_limits<double>::denorm_min());
}

TEST(JsonReader, RejectsWhatJsonDoesNotAllow) {
  struct Case {
    std::string text;
    std::size_t column;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"", 1, "an empty line"},
      {"[1,]", 4, "expected a value"},
      {R"({"a":1,})", 8, "expected a key"},
      {R"({"a" 1})", 6, "expected ':'"},
      {R"({"a":1 "b":2})", 8, "expected ',' or '}'"},
      {"[1 2]", 4, "expected ',' or ']'"},
      {"01", 2, "a leading zero"},
      {"1.", 3, "expected a digit after '.'"},
      {".5", 1, "expected a value"},
      {"+1", 1, "expected a value"},
      {"1e", 3, "exponent"},
      {"-", 2, "expected a digit"},
      {"NaN", 1, "non-finite number"},
      {"[Infinity]", 2, "non-finite number"},
      {"[-Infinity]", 2, "non-finite number"},
      {"1e400", 1, "overflows a double"},
      {"-1e400", 1, "overflows a double"},
      {"tru", 1, "invalid literal"},
      {"nul", 1, "invalid literal"},
      {R"("abc)", 1, "unterminated string"},
      {"\"a\tb\"", 3, "control character"},
      {R"("\x")", 2, "invalid escape"},
      {R"("\u12G4")", 2, "4 hex digits"},
      {R"("\ud800")", 2, "lone surrogate"},
      {R"("\udc00")", 2, "lone surrogate"},
      {"\"\xff\"", 2, "invalid UTF-8"},
      {"\"\xc0\xaf\"", 2, "invalid UTF-8"},  // overlong
      {"{} {}", 4, "unexpected text after"},
      {"// comment\n{}", 1, "expected a value"},
      {"{", 2, "unexpected end of line"},
      {R"({"a":)", 6, "unexpected end of line"},
  };
  for (const Case& c : cases) {
    bool ok = true;
    const Recorder r = Read(c.text, &ok);
    EXPECT_FALSE(ok) << c.text;
    EXPECT_EQ(r.column, c.column) << c.text << ": " << r.error;
    EXPECT_NE(r.error.find(c.reason), std::string::npos) << c.text << ": " << r.error;
  }
  // Nesting is bounded.
  bool ok = true;
  const Recorder deep = Read(std::string(100, '[') + std::string(100, ']'), &ok);
  EXPECT_FALSE(ok);
  EXPECT_NE(deep.error.find("nesting deeper"), std::string::npos) << deep.error;
}

TEST(JsonReader, DecodesStrings) {
  const Recorder r = Read(R"(["a\"b\\c\/d\b\f\n\r\t", "\u00e9\u20ac\ud83d\ude00", "é€😀"])");
  ASSERT_EQ(r.strings.size(), 3U) << r.error;
  EXPECT_EQ(r.strings[0], "a\"b\\c/d\b\f\n\r\t");
  EXPECT_EQ(r.strings[1], "\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80");
  EXPECT_EQ(r.strings[2], r.strings[1]);
}

TEST(JsonReader, StopsWhenTheHandlerSaysSo) {
  struct Stopper : Recorder {
    bool Key(const std::string& value) {
      Add("k:" + value);
      return value != "stop";
    }
  };
  Stopper stopper;
  std::string buffer;
  JsonLineReader<Stopper> reader(R"({"a": 1, "stop": 2, "b": 3})", &stopper, &buffer);
  EXPECT_FALSE(reader.Read());
  EXPECT_EQ(stopper.events, "{ k:a # k:stop");
  EXPECT_TRUE(stopper.error.empty()) << "not a syntax error";
}

}  // namespace
}  // namespace wbe::service
