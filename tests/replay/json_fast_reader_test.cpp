// The simdjson line reader (service/replay_json_fast.hpp) against the hand-written reference
// (service/replay_json.hpp): the same events, numbers (to the bit, sign of zero included),
// strings, stops, error columns and messages, on tricky lines and on thousands of mutations of
// a real replay line; and the fast path is really taken on ordinary lines.

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "service/replay_json_fast.hpp"

namespace wbe::service {
namespace {

/// Records every event as text; numbers by their bits.
struct Trace {
  std::string events;
  std::size_t column = 0;
  std::string error;
  bool result = false;
  std::string stop_at;  ///< a key that makes Key return false

  bool Null() { return Add("null"); }
  bool Boolean(bool value) { return Add(value ? "true" : "false"); }
  bool Number(double value) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    return Add("#" + std::to_string(bits));
  }
  bool String(const std::string& value) { return Add("s:" + value); }
  bool Key(const std::string& value) {
    Add("k:" + value);
    return value != stop_at;
  }
  bool StartObject() { return Add("{"); }
  bool EndObject() { return Add("}"); }
  bool StartArray() { return Add("["); }
  bool EndArray() { return Add("]"); }
  void SyntaxError(std::size_t at, std::string message) {
    column = at;
    error = std::move(message);
  }
  bool Add(const std::string& event) {
    events += ' ';
    events += event;
    return true;
  }
  bool operator==(const Trace& other) const {
    return events == other.events && column == other.column && error == other.error &&
           result == other.result;
  }
};

Trace Reference(std::string_view text, const std::string& stop_at = "") {
  Trace trace;
  trace.stop_at = stop_at;
  std::string buffer;
  trace.result = JsonLineReader<Trace>(text, &trace, &buffer).Read();
  return trace;
}

Trace Fast(FastJsonLineReader<Trace>* reader, std::string_view text,
           const std::string& stop_at = "") {
  Trace trace;
  trace.stop_at = stop_at;
  std::string buffer;
  trace.result = reader->Read(text, &trace, &buffer);
  return trace;
}

/// A line like the replay logs' (full-precision numbers, negative ones, nested objects).
std::string ReplayLikeLine() {
  std::string line = R"({"t":0.0123456789,"q":{)";
  const char* joints[] = {"torso_pitch", "l_elbow", "r_shoulder_pitch", "neck_yaw"};
  for (int i = 0; i < 4; ++i) {
    line += std::string(i > 0 ? "," : "") + "\"" + joints[i] + "\":" +
            std::to_string(-0.5 + 0.37 * i) + "1234567";
  }
  line += R"(},"dq":{"l_elbow":-1.25e-3},"ddq":{},"base":{"proper_acceleration":)"
          R"([0.1,-0.25,9.81],"angular_velocity":[0,0,-1E-2]},)"
          R"("ft":{"l_arm_ft":[1.5,-2.25,3,4e2,-5.5e-7,6]},"truth":{"x":[true,false,null,"é"]}})";
  return line;
}

TEST(JsonFastReader, OrdinaryLinesTakeTheSimdjsonPath) {
  FastJsonLineReader<Trace> reader(64);  // small: it must grow for the line
  const std::string line = ReplayLikeLine();
  const Trace fast = Fast(&reader, line);
  EXPECT_FALSE(reader.used_fallback());
  EXPECT_EQ(fast, Reference(line)) << fast.events << "\n" << Reference(line).events;
  EXPECT_TRUE(fast.result);
}

TEST(JsonFastReader, TrickyLinesGiveTheReferenceEvents) {
  const std::vector<std::string> lines = {
      "", " ", "{}", "[]", "5", "-0", "\"s\"", "null", "{} {}", "{},", "{\"a\":1,}",
      R"({"a" 1})", R"({"a":1 "b":2})", "{\"a\":[1 2]}", "{\"a\":01}", "{\"a\":1.}",
      "{\"a\":.5}", "{\"a\":+1}", "{\"a\":1e}", "{\"a\":-}", "{\"a\":NaN}", "{\"a\":Infinity}",
      "{\"a\":-Infinity}", "{\"a\":1e400}", "{\"a\":-1e400}", "{\"a\":1.5e-400}",
      "{\"a\":4.9406564584124654e-324}", "{\"a\":2.2250738585072011e-308}",
      "{\"a\":99999999999999999999999}", "{\"a\":18446744073709551615}",
      "{\"a\":18446744073709551616}", "{\"a\":-9223372036854775808}",
      "{\"a\":-9223372036854775809}", "{\"a\":9007199254740993}",
      "{\"a\":0.1000000000000000055511151231257827021181583404541015625000000001}",
      "{\"a\":-0}", "{\"a\":-0.0}", "{\"a\":-0e0}", "{\"a\":[-0,0,-0]}", "{\"-0\":1}",
      "{\"a\":tru}", "{\"a\":nul}", "{\"a\":\"abc}", "{\"a\":\"a\tb\"}", R"({"a":"\x"})",
      R"({"a":"\u12G4"})", R"({"a":"\ud800"})", R"({"a":"\udc00"})", R"({"a":"\ud83d\ude00"})",
      R"({"a":"\u00e9\n\/"})", "{\"a\":\"\xff\"}", "{\"a\":\"\xc0\xaf\"}",
      "{\"a\":\"\xed\xa0\x80\"}", "{\"a\":\"\xf4\x90\x80\x80\"}", "{\"\xc3\xa9\":\"\xe2\x82\xac\"}",
      "\xef\xbb\xbf{}", "// c\n{}", "{", "{\"a\":", "{\"a\":1", "{\"a\":[1,", "{\"a\":\x7f}",
      "{\"a\":{\"a\":{\"a\":{}}},\"a\":2}", "{\"t\":1}\r", " {\"t\":1}", "{\"t\":1} ",
      "{\"a\":\"\\u0000\"}", "{\"k\":[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]}",
  };
  FastJsonLineReader<Trace> reader;
  for (const std::string& line : lines) {
    const Trace expected = Reference(line);
    const Trace got = Fast(&reader, line);
    EXPECT_EQ(got, expected) << "line: " << line << "\nref:  " << expected.events << " | "
                             << expected.column << " " << expected.error
                             << "\nfast: " << got.events << " | " << got.column << " "
                             << got.error;
  }
  // Nesting around the reference's bound of 64 levels.
  for (const int depth : {63, 64, 65, 66, 100}) {
    for (const std::string inner : {"", "1"}) {
      const std::string line =
          "{\"a\":" + std::string(static_cast<std::size_t>(depth - 1), '[') + inner +
          std::string(static_cast<std::size_t>(depth - 1), ']') + "}";
      EXPECT_EQ(Fast(&reader, line), Reference(line)) << "depth " << depth << " " << inner;
    }
  }
}

TEST(JsonFastReader, StopsWhereTheReferenceStops) {
  FastJsonLineReader<Trace> reader;
  const std::string line = R"({"a": 1, "stop": [2, 3], "b": 3})";
  const Trace fast = Fast(&reader, line, "stop");
  EXPECT_FALSE(reader.used_fallback());
  EXPECT_EQ(fast, Reference(line, "stop"));
  EXPECT_FALSE(fast.result);
  EXPECT_EQ(fast.events, " { k:a #4607182418800017408 k:stop");
}

TEST(JsonFastReader, MutatedReplayLinesGiveTheReferenceEvents) {
  const std::string line = ReplayLikeLine();
  const std::string alphabet = "{}[]:,\" -+.0123456789eEtrufalsn\\u\t\x80\xff";
  std::mt19937 rng(14);
  FastJsonLineReader<Trace> reader;
  int fast_path = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::string text = line;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0:
          text[at] = c;
          break;
        case 1:
          text.insert(at, 1, c);
          break;
        default:
          text.erase(at, 1);
          break;
      }
    }
    const Trace expected = Reference(text);
    const Trace got = Fast(&reader, text);
    fast_path += reader.used_fallback() ? 0 : 1;
    ASSERT_EQ(got, expected) << "line: " << text << "\nref:  " << expected.column << " "
                             << expected.error << "\nfast: " << got.column << " " << got.error;
  }
  // Some mutations keep the line valid: those went through simdjson.
  EXPECT_GT(fast_path, 100);
}

}  // namespace
}  // namespace wbe::service
