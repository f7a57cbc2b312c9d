// FIELD.yaml round trip and bad files; the rig's field_map key and the controllers' map factory.

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/controller_field_map.hpp"
#include "ferro/model/field_file.hpp"
#include "ferro/model/field_fit.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("ferro_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

/// A small fit of the analytic map on a 40 mm square grid at 5 mm.
CalibratedFieldMap smallFit() {
  const MonopoleFieldMap truth = MonopoleFieldMap::fromRig(loadRig("paper"));
  std::vector<FieldSample> samples;
  FieldJet jet;
  for (int i = -4; i <= 4; ++i) {
    for (int j = -4; j <= 4; ++j) {
      const Vec2 p = Vec2(i, j) * 5e-3;
      truth.evaluate(p, 0, jet);
      for (int c = 0; c < kNumCoils; ++c) samples.push_back({p, c, 2.0, jet.b.col(c) * 2.0, std::nullopt});
    }
  }
  return fitFieldMap(samples);
}

class CalibrationFileTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { map_ = new CalibratedFieldMap(smallFit()); }
  static void TearDownTestSuite() { delete map_; }
  static CalibratedFieldMap* map_;
};
CalibratedFieldMap* CalibrationFileTest::map_ = nullptr;

TEST_F(CalibrationFileTest, RoundTripKeepsTheMap) {
  const fs::path file = freshDir("field_round_trip") / "FIELD.yaml";
  saveFieldFile(file.string(), *map_, {"a comment"});
  const CalibratedFieldMap loaded = loadFieldFile(file.string());
  EXPECT_EQ(loaded.grid().intervals_x, map_->grid().intervals_x);
  EXPECT_EQ(loaded.grid().intervals_y, map_->grid().intervals_y);
  EXPECT_NEAR(loaded.grid().spacing_m, map_->grid().spacing_m, 1e-15);
  ASSERT_EQ(loaded.region().vertices().size(), map_->region().vertices().size());
  for (size_t i = 0; i < loaded.region().vertices().size(); ++i) {
    EXPECT_LT((loaded.region().vertices()[i] - map_->region().vertices()[i]).norm(), 1e-15);
  }
  for (const Vec2& p : {Vec2(0.0, 0.0), Vec2(0.013, -0.019), Vec2(-0.02, 0.02)}) {
    FieldJet a, b;
    map_->evaluate(p, 3, a);
    loaded.evaluate(p, 3, b);
    EXPECT_LT((a.b - b.b).norm(), 1e-14 * a.b.norm());
    EXPECT_LT((a.d3[1] - b.d3[1]).norm(), 1e-12 * a.d3[1].norm());
    EXPECT_EQ(map_->contains(p), loaded.contains(p));
  }
}

struct BadField {
  std::string name, pattern, replacement, key, expected;
};

class CalibrationBadFieldFileTest : public CalibrationFileTest, public ::testing::WithParamInterface<BadField> {};

TEST_P(CalibrationBadFieldFileTest, IsRejectedNamingFileAndKey) {
  const BadField& bad = GetParam();
  const fs::path dir = freshDir("field_bad_" + bad.name);
  saveFieldFile((dir / "good.yaml").string(), *map_);
  const std::string text = readText(dir / "good.yaml");
  const std::string changed =
      std::regex_replace(text, std::regex(bad.pattern), bad.replacement, std::regex_constants::format_first_only);
  ASSERT_NE(changed, text) << bad.pattern;
  const std::string file = (dir / "bad.yaml").string();
  writeText(file, changed);
  try {
    loadFieldFile(file);
    FAIL() << "accepted " << bad.replacement;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file), std::string::npos) << message;
    EXPECT_EQ(e.key(), bad.key) << message;
    EXPECT_NE(message.find(bad.expected), std::string::npos) << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Field, CalibrationBadFieldFileTest,
    ::testing::Values(
        BadField{"degree", "degree: 5", "degree: 3", "degree", "quintic"},
        BadField{"format", "format: ferro-field-map-v1", "format: other", "format", "expected one of"},
        BadField{"intervals", "intervals: \\[(\\d+), (\\d+)\\]", "intervals: [$1]", "intervals", "expected [along x"},
        // Issue 18: 10005² coefficients (8 GB) were allocated before any check.
        BadField{"cells", "intervals: \\[(\\d+), (\\d+)\\]", "intervals: [10000, 10000]", "intervals",
                 "expected at most 10000 knot cells in all"},
        BadField{"spacing", "knot_spacing_mm: [0-9.]+", "knot_spacing_mm: 1", "region_mm", "spline rectangle"},
        BadField{"count", "bx_mt_per_a: \\[\\n    [^,]+,", "bx_mt_per_a: [\n", "coil_1.bx_mt_per_a",
                 "coefficients, got"},
        BadField{"nan", "by_mt_per_a: \\[\\n    [^,]+", "by_mt_per_a: [\n    .nan", "coil_1.by_mt_per_a[0]",
                 "expected a number"},
        BadField{"coil", "coil_5:", "coil_6:", "coil_6", "unknown key; did you mean 'coil_5'?"},
        BadField{"region", "region_mm:\\n  - \\[[^\\]]+\\]\\n  - \\[[^\\]]+\\]\\n",
                 "region_mm:\n  - [0, 0]\n  - [1, 0]\n  - [0, 1]\n  - [1, 1]\n", "region_mm", "convex"},
        BadField{"unknown", "origin_mm:", "origin_mm: [0, 0]\nshift_mm:", "shift_mm", "unknown key"}),
    [](const ::testing::TestParamInfo<BadField>& param_info) { return param_info.param.name; });

TEST(CalibrationFileErrorTest, MissingFileIsAClearError) {
  try {
    loadFieldFile("/nonexistent/FIELD.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/FIELD.yaml: cannot open"), std::string::npos) << e.what();
  }
  EXPECT_THROW(saveFieldFile("/nonexistent/dir/FIELD.yaml", smallFit()), ConfigError);
}

TEST_F(CalibrationFileTest, RigNamesTheControllersMapRelativeToItsFile) {
  const fs::path dir = freshDir("field_rig");
  fs::create_directories(dir / "maps");
  saveFieldFile((dir / "maps" / "FIELD.yaml").string(), *map_);
  const std::string paper = builtinRigText("paper");
  const std::string analytic = "field_map: {kind: analytic}";
  ASSERT_NE(paper.find(analytic), std::string::npos);
  std::string calibrated = paper;
  calibrated.replace(paper.find(analytic), analytic.size(), "field_map: {kind: calibrated, file: maps/FIELD.yaml}");
  writeText(dir / "rig.yaml", calibrated);

  const Rig rig = loadRig((dir / "rig.yaml").string());
  EXPECT_EQ(rig.field_map.kind, FieldMapSettings::Kind::kCalibrated);
  EXPECT_EQ(fs::path(rig.field_map.file), dir / "maps" / "FIELD.yaml");
  const std::unique_ptr<FieldMap> controllers = makeControllerFieldMap(rig);
  FieldJet a, b;
  controllers->evaluate(Vec2(0.01, 0.0), 1, a);
  map_->evaluate(Vec2(0.01, 0.0), 1, b);
  EXPECT_LT((a.b - b.b).norm(), 1e-14 * b.b.norm());
  EXPECT_FALSE(controllers->contains(Vec2(0.03, 0.0)));  // the small fit covers ±20 mm only
}

TEST(CalibrationRigTest, ThePaperRigPlansOnTheAnalyticMap) {
  const Rig rig = loadRig("paper");
  EXPECT_EQ(rig.field_map.kind, FieldMapSettings::Kind::kAnalytic);
  const std::unique_ptr<FieldMap> map = makeControllerFieldMap(rig);
  const MonopoleFieldMap nominal = MonopoleFieldMap::fromRig(rig);
  FieldJet a, b;
  map->evaluate(Vec2(0.004, -0.01), 3, a);
  nominal.evaluate(Vec2(0.004, -0.01), 3, b);
  EXPECT_EQ(a.b, b.b);
  EXPECT_EQ(a.d3[2], b.d3[2]);
  // Without the key the rig plans on the analytic map too.
  std::string text = builtinRigText("paper");
  text.erase(text.find("field_map:"));
  const fs::path file = freshDir("field_rig_nokey") / "rig.yaml";
  writeText(file, text);
  EXPECT_EQ(loadRig(file.string()).field_map.kind, FieldMapSettings::Kind::kAnalytic);
}

TEST(CalibrationRigTest, BadFieldMapKeysAreRejectedNamingTheKey) {
  const fs::path dir = freshDir("field_rig_bad");
  const std::string paper = builtinRigText("paper");
  const std::string analytic = "field_map: {kind: analytic}";
  auto keyOf = [&](const std::string& replacement) {
    std::string text = paper;
    text.replace(paper.find(analytic), analytic.size(), replacement);
    writeText(dir / "rig.yaml", text);
    try {
      loadRig((dir / "rig.yaml").string());
    } catch (const ConfigError& e) {
      return e.key() + ": " + e.what();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(keyOf("field_map: {kind: measured}").rfind("field_map.kind: ", 0), 0u);
  EXPECT_EQ(keyOf("field_map: {kind: calibrated}").rfind("field_map.file: ", 0), 0u);
  const std::string missing = keyOf("field_map: {kind: calibrated, file: nowhere.yaml}");
  EXPECT_EQ(missing.rfind("field_map.file: ", 0), 0u) << missing;
  EXPECT_NE(missing.find((dir / "nowhere.yaml").string()), std::string::npos) << missing;
  EXPECT_EQ(keyOf("field_map: {kind: analytic, file: FIELD.yaml}").rfind("field_map.file: ", 0), 0u);
  EXPECT_EQ(keyOf("field_map: {kind: analytic, fiel: x}").rfind("field_map.fiel: ", 0), 0u);
}

}  // namespace
}  // namespace ferro
