// The strict YAML reader under hostile input (issue 18): what it refuses, how it says so, and
// that it says so before the input can cost much.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/nearest_name.hpp"
#include "ferro/model/yaml_section.hpp"

namespace ferro {
namespace {

/// The message of the ConfigError that `read` throws; fails the test when it throws none.
template <typename Read>
std::string refusal(Read read) {
  try {
    read();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

std::string refusalOfText(const std::string& text) {
  return refusal([&] {
    YamlSection root = YamlSection::fromText(text, "t.yaml");
    root.finish();
  });
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "ferro_yaml_section_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(YamlSectionTest, AKeyGivenTwiceIsRefusedWithBothLines) {
  // yaml-cpp keeps both and looks up the first: the second used to be ignored silently.
  const std::string message = refusal([] {
    YamlSection root = YamlSection::fromText("a: 1\nb:\n  c: 2\n  c: 3\n", "t.yaml");
    root.section("b");
  });
  EXPECT_TRUE(contains(message, "t.yaml: key 'b.c': given twice (lines 3 and 4)")) << message;
}

TEST(YamlSectionTest, AKeyThatIsNotTextIsRefusedNamingTheLine) {
  // Used to escape as yaml-cpp's "bad conversion" (exit 1).
  const std::string message = refusalOfText("a: 1\n? [x, y]\n: 2\n");
  EXPECT_TRUE(contains(message, "line 2: a key must be plain text, got a list")) << message;
}

TEST(YamlSectionTest, AMisspeltRequiredKeyIsReportedAsTheTypoWithTheKeyMeant) {
  YamlSection root = YamlSection::fromText("diamter_mm: 26.4\n", "t.yaml");
  const std::string message = refusal([&] { root.number("diameter_mm", 0.0, 100.0); });
  EXPECT_TRUE(contains(message, "key 'diamter_mm': unknown key; did you mean 'diameter_mm'?")) << message;
}

TEST(YamlSectionTest, AnUnknownOptionalKeyIsReportedWithTheNearestKeyRead) {
  YamlSection root = YamlSection::fromText("camera_nosie_mm: 0.1\n", "t.yaml");
  root.number("camera_noise_mm", 0.0, 1.0, 0.05);
  root.number("seed", 0.0, 1.0, 0.0);
  const std::string message = refusal([&] { root.finish(); });
  EXPECT_TRUE(contains(message, "'camera_nosie_mm': unknown key; did you mean 'camera_noise_mm'?")) << message;
}

TEST(YamlSectionTest, AFarOffUnknownKeyGetsNoSuggestion) {
  YamlSection root = YamlSection::fromText("colour: red\n", "t.yaml");
  root.number("seed", 0.0, 1.0, 0.0);
  const std::string message = refusal([&] { root.finish(); });
  EXPECT_TRUE(contains(message, "'colour': unknown key")) << message;
  EXPECT_FALSE(contains(message, "did you mean")) << message;
}

TEST(YamlSectionTest, AHugeValueIsQuotedCutShort) {
  // A 50 MB scalar once produced 52 MB of stderr.
  const std::string value(1 << 20, 'x');
  YamlSection root = YamlSection::fromText("n: " + value + "\n", "t.yaml");
  const std::string message = refusal([&] { root.number("n", 0.0, 1.0); });
  EXPECT_LT(message.size(), 300u) << message.size();
  EXPECT_TRUE(contains(message, "(1048576 bytes in all)")) << message;
}

TEST(YamlSectionTest, ALongListIsRefusedBeforeItIsBuilt) {
  // 4 MB of list under an unknown key took 22 s and 1 GB before.
  std::string text = "junk: [";
  for (std::size_t i = 0; i <= bounds::kMaxYamlNodes; ++i) text += "1,";
  text += "1]\n";
  const std::string message = refusalOfText(text);
  EXPECT_TRUE(contains(message, "more than 300000 values")) << message;
}

TEST(YamlSectionTest, DeepNestingIsRefused) {
  const std::string text = "a: " + std::string(200, '[') + std::string(200, ']') + "\n";
  EXPECT_TRUE(contains(refusalOfText(text), "nested more than 32 lists or mappings deep"));
}

TEST(YamlSectionTest, AnchorsAndAliasesAreRefused) {
  EXPECT_TRUE(contains(refusalOfText("a: &x [1, 2]\nb: *x\n"), "anchors"));
}

TEST(YamlSectionTest, TextThatIsNotUtf8IsRefusedNamingTheLine) {
  const std::string message = refusalOfText("a: 1\nname: caf\xe9\n");
  EXPECT_TRUE(contains(message, "line 2: byte \\xE9 is not UTF-8 text")) << message;
}

TEST(YamlSectionTest, QuotedEscapesMayNotSmuggleControlCharacters) {
  YamlSection root = YamlSection::fromText("name: \"a\\x00b\"\n", "t.yaml");
  const std::string message = refusal([&] { root.text("name"); });
  EXPECT_TRUE(contains(message, "key 'name': byte \\x00 at position 1")) << message;
}

TEST(YamlSectionTest, ADirectoryADeviceAndAnOversizedFileAreRefusedByName) {
  // A directory used to fail as "basic_filebuf::underflow ... Is a directory" (exit 1); a
  // device such as /dev/zero would be read for ever.
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_TRUE(contains(refusal([&] { YamlSection::fromFile(dir); }), dir + ": is a directory"));
  EXPECT_TRUE(contains(refusal([] { YamlSection::fromFile("/dev/zero"); }), "/dev/zero: is not a regular file"));
  // Says it is empty, and reads on for the whole address space.
  EXPECT_TRUE(contains(refusal([] { YamlSection::fromFile("/proc/self/pagemap"); }), "is over 8388608 bytes"));
  const std::filesystem::path big = scratch("big.yaml");
  std::ofstream(big) << "a: " << std::string(bounds::kMaxInputFileBytes, '1') << "\n";
  EXPECT_TRUE(contains(refusal([&] { YamlSection::fromFile(big.string()); }), "bytes; at most 8388608 are accepted"));
}

TEST(NearestNameTest, FindsSlipsOfTheKeyboardAndNothingElse) {
  EXPECT_EQ(editDistance("diamter_mm", "diameter_mm"), 1u);
  EXPECT_EQ(editDistance("diametre_mm", "diameter_mm"), 1u);  // one swap
  EXPECT_EQ(nearestName("diamter_mm", {"center_mm", "diameter_mm", "omega_rad_s"}), "diameter_mm");
  EXPECT_EQ(nearestName("seed", {"speed_mm_s", "sed"}), "sed");
  EXPECT_EQ(nearestName("colour", {"seed", "plant"}), "");
  EXPECT_EQ(nearestName("ab", {"xy"}), "");
}

}  // namespace
}  // namespace ferro
