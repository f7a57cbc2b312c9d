// `ferro measure-field` and `ferro calibrate`: the measurement CSV, the report, and exit code 2
// with a message naming the file and line for every kind of bad input.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/calibrate.hpp"
#include "ferro/app/measure_field.hpp"
#include "ferro/app/measurement_csv.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::app {
namespace {

using testing::contains;

namespace fs = std::filesystem;
using testing::runFerro;

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A good training file (the default paper grid of `ferro measure-field`) and a validation
/// file with gradients, made in-process once; the program itself runs where its exit code and
/// output are the point.
class CalibrationCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // CTest runs every test in a process of its own, in parallel: one directory per process.
    dir_ = new fs::path(testing::freshDir("calibration_cli_" + std::to_string(::getpid())));
    const MonopoleFieldMap truth = MonopoleFieldMap::fromRig(loadRig("paper"));
    MeasureFieldOptions probe;
    writeMeasurements(train().string(), simulateMeasurements(truth, 2.5, probe), false);
    probe.random_points = 60;
    probe.seed = 2;
    probe.with_gradients = true;
    writeMeasurements(validation().string(), simulateMeasurements(truth, 2.5, probe), true);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path train() { return *dir_ / "M.csv"; }
  static fs::path validation() { return *dir_ / "V.csv"; }
  static fs::path* dir_;
};
fs::path* CalibrationCliTest::dir_ = nullptr;

TEST(CalibrationMeasureFieldTest, WritesTheContractColumns) {
  const fs::path dir = testing::freshDir("calibration_measure");
  const auto r = runFerro("measure-field --with-gradients --out " + (dir / "M.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "253 positions x 5 coils at 2.5 A")) << r.output;
  // Nobody should take these for readings of a real rig.
  EXPECT_TRUE(contains(r.output, "simulated readings of the simulated plant, not of a real rig")) << r.output;
  std::ifstream in(dir / "M.csv");
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "x_mm,y_mm,coil,current_a,bx_mt,by_mt,dbx_dx_t_per_m,dbx_dy_t_per_m,dby_dx_t_per_m,dby_dy_t_per_m");
  EXPECT_EQ(first.rfind("-45.000000,0.000000,1,2.5,", 0), 0u) << first;
  EXPECT_EQ(readMeasurements((dir / "M.csv").string()).size(), 253u * kNumCoils);
}

TEST_F(CalibrationCliTest, CalibrateWritesTheFieldMapTheReportAndTheTable) {
  const fs::path field = *dir_ / "FIELD.yaml", report = *dir_ / "R.json";
  const auto r = runFerro("calibrate " + train().string() + " --out " + field.string() + " --validate " +
                          validation().string() + " --report " + report.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "train     all      1265")) << r.output;
  EXPECT_TRUE(contains(r.output, "validate  all")) << r.output;
  EXPECT_TRUE(contains(readText(field), "format: ferro-field-map-v1"));
  const nlohmann::json j = nlohmann::json::parse(readText(report));
  for (const char* key :
       {"train_b_rms_mt", "train_b_max_mt", "validate_b_rms_mt", "validate_b_max_mt", "validate_grad_rms_t_per_m"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j[key].is_number()) << key;
  }
  // The probe's noise (0.05 mT per component) and position error (0.1 mm) set the residuals.
  EXPECT_GT(j["train_b_rms_mt"].get<double>(), 0.06);
  EXPECT_LT(j["train_b_rms_mt"].get<double>(), 0.2);
  EXPECT_LT(j["validate_b_rms_mt"].get<double>(), 0.3);
  EXPECT_LT(j["validate_grad_rms_t_per_m"].get<double>(), 0.1);
  EXPECT_EQ(j["per_coil"].size(), 5u);
}

TEST_F(CalibrationCliTest, WithoutValidationTheValidationKeysAreNull) {
  CalibrateOptions options;
  options.measurements = train().string();
  options.out = (*dir_ / "F0.yaml").string();
  options.report = (*dir_ / "R0.json").string();
  std::ostringstream table;
  calibrate(options, table);
  const nlohmann::json j = nlohmann::json::parse(readText(options.report));
  EXPECT_TRUE(j["train_b_rms_mt"].is_number());
  for (const char* key : {"validate_b_rms_mt", "validate_b_max_mt", "validate_grad_rms_t_per_m"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j[key].is_null()) << key;
  }
  EXPECT_FALSE(contains(table.str(), "validate")) << table.str();
}

/// The training file with line `line` (1 = header) replaced, or removed when `text` is empty;
/// or, for line 0, cut to its first `keep` rows.
std::string editedTrain(const fs::path& source, int line, const std::string& text, int keep = -1) {
  std::ifstream in(source);
  std::ostringstream out;
  std::string row;
  for (int n = 1; std::getline(in, row); ++n) {
    if (keep >= 0 && n > keep + 1) break;
    if (n == line) {
      if (!text.empty()) out << text << "\n";
    } else {
      out << row << "\n";
    }
  }
  return out.str();
}

struct BadCsv {
  std::string name;
  int line;
  std::string text;
  int keep;
  std::string expected;
};

class CalibrationBadCsvTest : public CalibrationCliTest, public ::testing::WithParamInterface<BadCsv> {};

TEST_P(CalibrationBadCsvTest, IsRejectedNamingFileAndProblemAndWritesNothing) {
  const BadCsv& bad = GetParam();
  CalibrateOptions options;
  options.measurements =
      testing::writeFile(*dir_ / ("bad-" + bad.name + ".csv"), editedTrain(train(), bad.line, bad.text, bad.keep));
  options.out = (*dir_ / ("bad-" + bad.name + ".yaml")).string();
  std::ostringstream table;
  try {
    calibrate(options, table);
    FAIL() << "accepted " << bad.name;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(options.measurements + ": ", 0), 0u) << message;
    EXPECT_TRUE(contains(message, bad.expected)) << message;
  }
  EXPECT_FALSE(fs::exists(options.out));
  // The program says the same and exits 2.
  const auto r = runFerro("calibrate " + options.measurements + " --out " + options.out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "ferro: " + options.measurements + ": ")) << r.output;
  EXPECT_TRUE(contains(r.output, bad.expected)) << r.output;
  EXPECT_FALSE(fs::exists(options.out));
}

TEST_F(CalibrationCliTest, ABadValidationFileExitsTwoNamingIt) {
  std::ifstream in(validation());
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  row.replace(row.rfind(',') + 1, std::string::npos, "nan");
  const std::string file = testing::writeFile(*dir_ / "bad-validation.csv", header + "\n" + row + "\n");
  const fs::path out = *dir_ / "bad-validation.yaml";
  const auto r = runFerro("calibrate " + train().string() + " --out " + out.string() + " --validate " + file);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, file + ": line 2: column 'dby_dy_t_per_m': expected a finite number, got 'nan'"))
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CalibrationCliTest, AValidationFileWithoutGradientsScoresTheFieldOnly) {
  CalibrateOptions options;
  options.measurements = train().string();
  options.validate = train().string();
  options.out = (*dir_ / "F1.yaml").string();
  options.report = (*dir_ / "R1.json").string();
  std::ostringstream table;
  calibrate(options, table);
  const nlohmann::json j = nlohmann::json::parse(readText(options.report));
  EXPECT_TRUE(j["validate_b_rms_mt"].is_number());
  EXPECT_DOUBLE_EQ(j["validate_b_rms_mt"].get<double>(), j["train_b_rms_mt"].get<double>());
  EXPECT_TRUE(j["validate_grad_rms_t_per_m"].is_null());
  EXPECT_TRUE(j["validate_grad_max_t_per_m"].is_null());
}

INSTANTIATE_TEST_SUITE_P(
    Csv, CalibrationBadCsvTest,
    ::testing::Values(BadCsv{"missing_column", 1, "x_mm,y_mm,coil,current_a,bx_mt", -1,
                             "line 1: missing column 'by_mt'"},
                      BadCsv{"unknown_column", 1, "x_mm,y_mm,coil,current_a,bx_mt,bz_mt", -1, "unknown column 'bz_mt'"},
                      BadCsv{"some_gradients", 1, "x_mm,y_mm,coil,current_a,bx_mt,by_mt,dbx_dx_t_per_m", -1,
                             "all four gradient columns"},
                      BadCsv{"nan", 3, "-45.000000,0.000000,2,2.5,nan,1.0", -1,
                             "line 3: column 'bx_mt': expected a finite number, got 'nan'"},
                      BadCsv{"text", 4, "-45.000000,0.000000,3,two,1.0,1.0", -1,
                             "line 4: column 'current_a': expected a finite number"},
                      BadCsv{"fields", 5, "-45.000000,0.000000,4,2.5,1.0", -1, "line 5: expected 6 fields, got 5"},
                      BadCsv{"unknown_coil", 6, "-45.000000,0.000000,6,2.5,1.0,1.0", -1,
                             "line 6: column 'coil': expected a coil number 1..5, got '6'"},
                      BadCsv{"zero_current", 7, "-40.000000,-20.000000,1,0,1.0,1.0", -1,
                             "line 7: column 'current_a': expected a non-zero current"},
                      BadCsv{"conflict", 7, "-45.000000,0.000000,1,2.5,-7.0,0.0", -1,
                             "line 7: repeats the point (-45, 0) mm of coil 1 from line 2"},
                      BadCsv{"too_few", 0, "", 50, "coil 1 has 10 rows; the fit needs at least 16"},
                      BadCsv{"no_rows", 0, "", 0, "line 2: expected at least one measurement row"}),
    [](const ::testing::TestParamInfo<BadCsv>& param_info) { return param_info.param.name; });

TEST_F(CalibrationCliTest, RepeatsWithinTheToleranceAreFittedTogether) {
  std::string text = readText(train());
  // Line 2 again with a reading 0.1 mT off: a repeat, not a conflict.
  text += "-45.000000,0.000000,1,2.5,-2.3555754560701593,0.03355238004834613\n";
  CalibrateOptions options;
  options.measurements = testing::writeFile(*dir_ / "repeat.csv", text);
  options.out = (*dir_ / "repeat.yaml").string();
  std::ostringstream table;
  EXPECT_NO_THROW(calibrate(options, table));
  const auto strict =
      runFerro("calibrate " + options.measurements + " --out " + options.out + " --repeat-tolerance-mt 0.01");
  EXPECT_EQ(strict.exit_code, 2) << strict.output;
  EXPECT_TRUE(contains(strict.output, "repeats the point")) << strict.output;
}

TEST_F(CalibrationCliTest, CollinearMeasurementsCannotBeFitted) {
  std::ifstream in(train());
  std::string row, text;
  std::getline(in, row);
  text = row + "\n";
  while (std::getline(in, row)) {
    if (row.find(",0.000000,") != std::string::npos) text += row + "\n";  // the line y = 0 only
  }
  CalibrateOptions options;
  options.measurements = testing::writeFile(*dir_ / "line.csv", text);
  options.out = (*dir_ / "line.yaml").string();
  std::ostringstream table;
  try {
    calibrate(options, table);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_TRUE(
        contains(e.what(), options.measurements + ": cannot fit these measurements: coil 1: the points span no area"))
        << e.what();
  }
}

TEST_F(CalibrationCliTest, UnreadableValidationAndUnwritableOutputsAreConfigErrors) {
  CalibrateOptions options;
  options.measurements = train().string();
  options.out = (*dir_ / "F.yaml").string();
  options.validate = "/nonexistent/V.csv";
  std::ostringstream table;
  EXPECT_THROW(calibrate(options, table), ConfigError);
  EXPECT_FALSE(fs::exists(options.out));
  options.validate.clear();
  options.report = "/nonexistent/dir/R.json";
  EXPECT_THROW(calibrate(options, table), ConfigError);
  MeasureFieldOptions probe;
  probe.out = "/nonexistent/dir/M.csv";
  EXPECT_THROW(measureField(probe, table), ConfigError);
}

TEST(CalibrationMeasureFieldTest, OptionsThatMeasureNothingAreRejected) {
  const MonopoleFieldMap truth = MonopoleFieldMap::fromRig(loadRig("paper"));
  MeasureFieldOptions o;
  o.reach_m = 1e-3;
  o.grid_m = o.step_m = 0.01;
  EXPECT_THROW(simulateMeasurements(truth, 2.5, o), InputError);
  o = MeasureFieldOptions{};
  o.noise_t = -1.0;
  EXPECT_THROW(simulateMeasurements(truth, 2.5, o), InputError);
  o = MeasureFieldOptions{};
  EXPECT_THROW(simulateMeasurements(truth, 0.0, o), InputError);
  o.random_points = 0;
  EXPECT_THROW(simulateMeasurements(truth, 2.5, o), InputError);
}

TEST(CalibrationCliArgsTest, BadArgumentsAndFilesExitTwo) {
  const fs::path dir = testing::freshDir("calibration_args");
  const std::string m = (dir / "M.csv").string();
  ASSERT_EQ(runFerro("measure-field --grid-mm 40 --out " + m).exit_code, 0);
  struct Case {
    std::string args, expected;
  };
  for (const Case& c :
       {Case{"calibrate /nonexistent/M.csv --out x.yaml", "/nonexistent/M.csv: cannot open"},
        Case{"calibrate " + m, "--out"},
        Case{"calibrate " + m + " --out " + (dir / "F.yaml").string() + " --knot-spacing-mm -5", "--knot-spacing-mm"},
        Case{"calibrate " + m + " --out " + (dir / "F.yaml").string() + " --smoothness 0", "--smoothness"},
        Case{"calibrate " + m + " --out /nonexistent/dir/F.yaml", "/nonexistent/dir/F.yaml: cannot write"},
        Case{"calibrate " + m + " --out " + m, "is the measurement file it would be made from"},
        Case{"calibrate " + m + " --out " + (dir / "F.yaml").string() + " --report " + (dir / "F.yaml").string(),
             "are the same file"},
        Case{"measure-field --step-mm 7 --out " + m, "(--grid-mm) must be a whole number of steps (--step-mm)"},
        Case{"measure-field --current-a 3 --out " + m, "exceeds the rig's limit"},
        Case{"measure-field --rig /nonexistent/rig.yaml --out " + m, "/nonexistent/rig.yaml"},
        Case{"measure-field --rig paper --scenario x.yaml --out " + m, "excludes"}}) {
    const auto r = runFerro(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, c.expected)) << c.args << "\n" << r.output;
  }
}

TEST(CalibrationCliArgsTest, HelpListsTheOptions) {
  const auto cal = runFerro("calibrate --help");
  EXPECT_EQ(cal.exit_code, 0);
  for (const char* option : {"--out", "--validate", "--report", "--knot-spacing-mm", "--smoothness", "--curl-weight"}) {
    EXPECT_TRUE(contains(cal.output, option)) << option;
  }
  const auto mf = runFerro("measure-field --help");
  EXPECT_EQ(mf.exit_code, 0);
  EXPECT_TRUE(contains(mf.output, "SIMULATED probe readings")) << mf.output;
  EXPECT_TRUE(contains(mf.output, "Not a measurement of a real rig")) << mf.output;
  for (const char* option : {"--scenario", "--rig", "--grid-mm", "--step-mm", "--noise-mt", "--position-error-mm",
                             "--seed", "--with-gradients"}) {
    EXPECT_TRUE(contains(mf.output, option)) << option;
  }
}

TEST(CalibrationCsvTest, WriteThenReadKeepsEverySample) {
  const fs::path file = testing::freshDir("calibration_csv") / "S.csv";
  Mat2 g;
  g << 0.1, -0.2, -0.2, 0.3;
  const std::vector<FieldSample> samples{{Vec2(0.0125, -0.003), 2, -1.5, Vec2(1.25e-3, -3e-4), g},
                                         {Vec2(-0.04, 0.02), 4, 2.5, Vec2(-6e-3, 7.5e-3), g * 2.0}};
  writeMeasurements(file.string(), samples, true);
  const std::vector<FieldSample> read = readMeasurements(file.string());
  ASSERT_EQ(read.size(), samples.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_LT((read[i].position - samples[i].position).norm(), 1e-9);
    EXPECT_EQ(read[i].coil, samples[i].coil);
    EXPECT_EQ(read[i].current_a, samples[i].current_a);
    EXPECT_LT((read[i].field_t - samples[i].field_t).norm(), 1e-18);
    ASSERT_TRUE(read[i].gradient_t_per_m.has_value());
    EXPECT_EQ(*read[i].gradient_t_per_m, *samples[i].gradient_t_per_m);
  }
  EXPECT_THROW(writeMeasurements("/nonexistent/dir/S.csv", samples, false), ConfigError);
}

}  // namespace
}  // namespace ferro::app
