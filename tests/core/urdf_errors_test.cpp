/// Broken URDFs (fixtures/*.urdf, one defect each) and bad model options: each is rejected with
/// a ModelError whose text names the file, the offending element, and the line when the
/// element has one. The expected line is found in the fixture's own text, not hard-coded.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "wbe/core/model.hpp"

namespace wbe::core {
namespace {

/// 1-based line of the n-th (1-based) line containing `marker` in a fixture; 0 if absent.
int LineOf(const std::string& fixture, const std::string& marker, int nth = 1) {
  std::ifstream in(test::FixturePath(fixture));
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find(marker) != std::string::npos && --nth == 0) {
      return number;
    }
  }
  return 0;
}

struct BrokenCase {
  std::string fixture;
  std::vector<std::string> must_contain;  ///< element kind and name, what is wrong
  std::string line_marker;                ///< text on the offending line ("" = no line check)
  int nth = 1;                            ///< which occurrence of the marker
};

void PrintTo(const BrokenCase& c, std::ostream* os) { *os << c.fixture; }

class BrokenUrdf : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenUrdf, IsRejectedWithFileElementAndLine) {
  const BrokenCase& c = GetParam();
  const std::filesystem::path path = test::FixturePath(c.fixture);
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const std::string msg = test::ModelErrorMessage([&] { (void)Model::FromUrdfFile(path); });
  EXPECT_CONTAINS(msg, c.fixture);
  for (const std::string& part : c.must_contain) {
    EXPECT_CONTAINS(msg, part);
  }
  if (!c.line_marker.empty()) {
    const int line = LineOf(c.fixture, c.line_marker, c.nth);
    ASSERT_GT(line, 0) << "marker not in fixture: " << c.line_marker;
    // "file:line: ..." as the loader writes it (core/src/urdf_loader.cpp, Where()).
    EXPECT_CONTAINS(msg, c.fixture + ":" + std::to_string(line) + ":");
  }
  // The same text from a string names the given source instead of the path.
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  const std::string from_string = test::ModelErrorMessage(
      [&] { (void)Model::FromUrdfString(text.str(), {}, "inline-" + c.fixture); });
  EXPECT_CONTAINS(from_string, "inline-" + c.fixture);
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BrokenUrdf,
    ::testing::Values(
        BrokenCase{"not_xml.urdf", {"XML"}, "<link name=\"forearm\" mass>"},
        BrokenCase{"massless_moving_link.urdf",
                   {"joint 'elbow'", "'forearm'", "inertia"},
                   "<joint name=\"elbow\""},
        BrokenCase{"negative_eigenvalue_inertia.urdf",
                   {"link 'forearm'", "positive definite"},
                   "<link name=\"forearm\""},
        BrokenCase{"negative_mass.urdf", {"link 'forearm'", "negative"}, "<link name=\"forearm\""},
        BrokenCase{"two_parents.urdf",
                   {"joint 'base_hand'", "'hand'", "joint 'left_hand'"},
                   "<joint name=\"base_hand\""},
        BrokenCase{"loop.urdf", {"cycle", "joint '"}, ""},
        BrokenCase{"two_roots.urdf", {"root", "'base'", "'stray'"}, ""},
        BrokenCase{"sensor_missing_joint.urdf",
                   {"sensor 'arm_ft'", "'arm_sensor_joint'"},
                   "<sensor name=\"arm_ft\""},
        BrokenCase{"sensor_joint_not_fixed.urdf",
                   {"sensor 'arm_ft'", "'shoulder'", "fixed"},
                   "<sensor name=\"arm_ft\""},
        BrokenCase{"duplicate_link.urdf", {"link 'upper'", "twice"}, "<link name=\"upper\"", 2},
        BrokenCase{"duplicate_joint.urdf",
                   {"joint 'shoulder'", "twice"},
                   "<joint name=\"shoulder\"",
                   2},
        BrokenCase{"duplicate_sensor.urdf",
                   {"sensor 'arm_ft'", "twice"},
                   "<sensor name=\"arm_ft\"",
                   2},
        BrokenCase{"joint_missing_link.urdf",
                   {"joint 'elbow'", "'forearm'"},
                   "<joint name=\"elbow\""}),
    [](const ::testing::TestParamInfo<BrokenCase>& param_info) {
      std::string name = param_info.param.fixture.substr(0, param_info.param.fixture.find('.'));
      return name;
    });

TEST(DubiousUrdf, TriangleInequalityIsAWarningNamingLinkAndLine) {
  // Several official iCub models have such inertias and must load (icub_test.cpp), so this is
  // not an error; it must not pass silently either.
  const std::string fixture = "triangle_inequality_inertia.urdf";
  const Model model = Model::FromUrdfFile(test::FixturePath(fixture));
  ASSERT_EQ(model.warnings().size(), 1u);
  const std::string& warning = model.warnings()[0];
  EXPECT_CONTAINS(warning, "link 'forearm'");
  EXPECT_CONTAINS(warning, "triangle");
  EXPECT_CONTAINS(warning, fixture + ":" + std::to_string(LineOf(fixture, "<link name=\"forearm\"")) +
                               ":");
}

TEST(BrokenUrdf, TheLoopIsNamed) {
  // Which joint of a -> b -> c -> a is reported is the loader's choice; it must be one of them.
  const std::string msg = test::ModelErrorMessage(
      [] { (void)Model::FromUrdfFile(test::FixturePath("loop.urdf")); });
  const bool names_one = msg.find("'a_b'") != std::string::npos ||
                         msg.find("'b_c'") != std::string::npos ||
                         msg.find("'c_a'") != std::string::npos;
  EXPECT_TRUE(names_one) << msg;
}

TEST(BadOptions, UnknownSelectedSensor) {
  ModelOptions options;
  options.sensors = std::vector<std::string>{"arm_ft", "wrist_ft"};
  const std::string msg = test::ModelErrorMessage(
      [&] { (void)Model::FromUrdfFile(test::FixturePath("sensor_arm.urdf"), options); });
  EXPECT_CONTAINS(msg, "sensor_arm.urdf");
  EXPECT_CONTAINS(msg, "'wrist_ft'");
  EXPECT_CONTAINS(msg, "arm_ft");  // lists the sensors the URDF has
}

TEST(BadOptions, UnknownBaseLink) {
  ModelOptions options;
  options.base_link = "pelvis";
  const std::string msg = test::ModelErrorMessage(
      [&] { (void)Model::FromUrdfFile(test::FixturePath("sensor_arm.urdf"), options); });
  EXPECT_CONTAINS(msg, "sensor_arm.urdf");
  EXPECT_CONTAINS(msg, "base link 'pelvis'");
}

TEST(BadOptions, TheGoodFixtureLoads) {
  const Model model = Model::FromUrdfFile(test::FixturePath("sensor_arm.urdf"));
  EXPECT_EQ(model.nq(), 1);
  EXPECT_EQ(model.sensors().size(), 1u);
}

TEST(BrokenUrdf, MissingFile) {
  const std::string msg = test::ModelErrorMessage(
      [] { (void)Model::FromUrdfFile(test::FixturePath("no_such_file.urdf")); });
  EXPECT_CONTAINS(msg, "no_such_file.urdf");
}

TEST(BrokenUrdf, EmptyText) {
  const std::string msg =
      test::ModelErrorMessage([] { (void)Model::FromUrdfString("", {}, "empty.urdf"); });
  EXPECT_CONTAINS(msg, "empty.urdf");
}

/// urdfdom formats some parse errors with the attribute value inside the printf format, so a
/// '%' in an origin's xyz ("%0n05", found by the `urdf` fuzz target) wrote through a null
/// pointer. Refused first, naming the element, attribute, value and line; a percent-encoded
/// mesh filename is not a problem.
TEST(BrokenUrdf, APercentInAnAttributeIsRefusedBeforeUrdfdomFormatsIt) {
  std::ifstream in(test::FixturePath("sensor_arm.urdf"));
  std::ostringstream text;
  text << in.rdbuf();
  const std::string good = text.str();
  const std::size_t xyz = good.find("xyz=\"");
  ASSERT_NE(xyz, std::string::npos);
  std::string bad = good;
  bad.insert(xyz + 5, "%0n");
  const int line = 1 + static_cast<int>(std::count(good.begin(), good.begin() +
                                                   static_cast<std::ptrdiff_t>(xyz), '\n'));
  const std::string msg =
      test::ModelErrorMessage([&] { (void)Model::FromUrdfString(bad, {}, "percent.urdf"); });
  EXPECT_CONTAINS(msg, "percent.urdf:" + std::to_string(line) + ": <");
  EXPECT_CONTAINS(msg, "> xyz=\"%0n");
  EXPECT_CONTAINS(msg, "a '%' has no place in a URDF value");
}

/// Text that TinyXML must not be given (core/src/urdf_loader.hpp, CheckXmlText): the `urdf`
/// fuzz target's input, 15 bytes whose last is a UTF-8 lead byte with nothing after it, made
/// TinyXML read past the end of the string (AddressSanitizer: stack-buffer-overflow in
/// TiXmlBase::GetEntity). Each is a ModelError naming the source, line and column; well-formed
/// UTF-8 in a comment still loads.
TEST(BrokenUrdf, TextThatIsNotUtf8OrHoldsANulIsRefusedWithLineAndColumn) {
  const std::string found("<l\xda" "ine>\n\xe0\xdd<\x94\x93 \xd0", 15);
  std::string msg =
      test::ModelErrorMessage([&] { (void)Model::FromUrdfString(found, {}, "fuzz.urdf"); });
  EXPECT_CONTAINS(msg, "fuzz.urdf:1: not UTF-8 text: a malformed character (byte 0xDA, column 3)");

  std::ifstream in(test::FixturePath("sensor_arm.urdf"));
  std::ostringstream text;
  text << in.rdbuf();
  const std::string good = text.str();
  ASSERT_FALSE(good.empty());
  // Cut short at the very end (what TinyXML overran), malformed in the middle, a NUL.
  const auto lines = static_cast<int>(std::count(good.begin(), good.end(), '\n'));
  msg = test::ModelErrorMessage(
      [&] { (void)Model::FromUrdfString(good + "\xe2\x82", {}, "cut.urdf"); });
  EXPECT_CONTAINS(msg, "cut.urdf:" + std::to_string(lines + 1) +
                           ": not UTF-8 text: a character cut short by the end of the text "
                           "(byte 0xE2, column 1)");
  const std::size_t second_line = good.find('\n') + 1;
  std::string bad = good;
  bad.insert(second_line, "<!-- \xed\xa0\x80 -->");  // a surrogate, U+D800
  msg = test::ModelErrorMessage([&] { (void)Model::FromUrdfString(bad, {}, "mid.urdf"); });
  EXPECT_CONTAINS(msg, "mid.urdf:2: not UTF-8 text: a malformed character (byte 0xED, column 6)");
  bad = good;
  bad.insert(second_line, std::string("<!-- \0 -->", 10));
  msg = test::ModelErrorMessage([&] { (void)Model::FromUrdfString(bad, {}, "nul.urdf"); });
  EXPECT_CONTAINS(msg, "nul.urdf:2: a NUL byte: a URDF is text (byte 0x00, column 6)");
  bad = good;
  bad.insert(second_line, "<!-- \xc0\xaf overlong -->");
  msg = test::ModelErrorMessage([&] { (void)Model::FromUrdfString(bad, {}, "overlong.urdf"); });
  EXPECT_CONTAINS(msg, "overlong.urdf:2: not UTF-8 text: a byte that cannot start a character");

  // Two-, three- and four-byte characters are text like any other.
  bad = good;
  bad.insert(second_line, "<!-- caf\xc3\xa9, \xe2\x86\x92, \xf0\x9f\xa4\x96 -->\n");
  EXPECT_EQ(Model::FromUrdfString(bad, {}, "utf8.urdf").nq(), 1);
}

}  // namespace
}  // namespace wbe::core
