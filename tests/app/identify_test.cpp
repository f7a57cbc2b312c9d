// `ferro identify`: closed-loop runs of the simulated rig whose droplet's true drag and force
// coefficient are 40 % off what the rig file says (plant.drag_scale, plant.force_scale) are
// identified within 5 %, in-process and through the program, and the rig file it writes says
// so; bad logs exit 2 naming the file and the line.

#include "ferro/app/identify.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"
#include "ferro/model/rig.hpp"
#include "test_support.hpp"

namespace ferro::app {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct Case {
  double drag_scale, force_scale;
  fs::path log;
};

/// The 0.4 rad/s paper circle (19 s) with the NMPC on the ideal profile, the plant's droplet
/// scaled as given.
fs::path simulatedLog(const fs::path& dir, double drag_scale, double force_scale) {
  std::ifstream in(std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w04-none.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string scenario = text.str();
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = scenario.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    scenario.replace(at, from.size(), to);
  };
  char plant[96];
  std::snprintf(plant, sizeof plant, "disabled_coils: [], drag_scale: %.1f, force_scale: %.1f}", drag_scale,
                force_scale);
  replace("disabled_coils: []}", plant);
  // The plant of eq. (5), whose drag identify's fit assumes: on the paper profile's floor part of
  // the pull holds the droplet against its pinning (docs/calibration.md says what identify makes
  // of that).
  replace("profile: paper", "profile: ideal");
  const fs::path file = dir / ("scaled-" + std::to_string(static_cast<int>(drag_scale * 10)) + ".yaml");
  std::ofstream(file) << scenario;
  SimulationOptions options;
  options.controller = "nmpc";
  options.camera = false;
  options.out_dir = (dir / file.stem()).string();
  runSimulation(loadScenario(file.string()), options);
  return dir / file.stem() / "log.csv";
}

class IdentifyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // CTest runs every test in a process of its own, in parallel: one directory per process.
    dir_ = new fs::path(testing::freshDir("identify_" + std::to_string(::getpid())));
    cases_ = new std::vector<Case>{{1.4, 0.6, {}}, {0.6, 1.4, {}}};
    for (Case& c : *cases_) c.log = simulatedLog(*dir_, c.drag_scale, c.force_scale);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete cases_;
    cases_ = nullptr;
  }
  static fs::path* dir_;
  static std::vector<Case>* cases_;
};
fs::path* IdentifyTest::dir_ = nullptr;
std::vector<Case>* IdentifyTest::cases_ = nullptr;

IdentifyOptions optionsFor(const fs::path& log) {
  IdentifyOptions options;
  options.log = log.string();
  // The simulated coils' lag (PlantSettings::coil_time_constant_s); the first second is the start-up.
  options.fit.coil_time_constant_s = 0.005;
  options.from_s = 1.0;
  return options;
}

TEST_F(IdentifyTest, ClosedLoopRunsGiveTheTrueDragAndForceWithinFivePercent) {
  const Rig rig = loadRig("paper");
  for (const Case& c : *cases_) {
    std::ostringstream printed;
    const nlohmann::json report = identify(optionsFor(c.log), printed);
    const double drag = rig.droplet.drag_n_s_per_m * c.drag_scale;
    const double force = rig.droplet.forceCoefficient() * c.force_scale;
    std::printf(
        "drag x%.1f, force x%.1f: k_d %+.2f %% (± %.2f %%), k %+.2f %% (± %.2f %%)\n", c.drag_scale, c.force_scale,
        100 * (report["drag_n_s_per_m"].get<double>() / drag - 1), 100 * report["drag_rel_error"].get<double>(),
        100 * (report["force_coefficient"].get<double>() / force - 1), 100 * report["force_rel_error"].get<double>());
    EXPECT_NEAR(report["drag_n_s_per_m"].get<double>() / drag, 1.0, 0.05) << printed.str();
    EXPECT_NEAR(report["force_coefficient"].get<double>() / force, 1.0, 0.05) << printed.str();
    EXPECT_TRUE(report["time_constant_identified"].get<bool>());
    EXPECT_TRUE(contains(printed.str(), "drag k_d")) << printed.str();
  }
}

TEST_F(IdentifyTest, ATimeConstantKnownTooPoorlyKeepsTheRigsDragAndWritesOnlyKOverKd) {
  const Rig rig = loadRig("paper");
  IdentifyOptions options = optionsFor(cases_->front().log);
  // No time constant is known well enough for this: the fallback the command takes for a log
  // without transients.
  options.max_time_constant_error = 0.0;
  options.out = (testing::freshDir("identify_fallback") / "rig.yaml").string();
  std::ostringstream printed;
  const nlohmann::json report = identify(options, printed);
  EXPECT_FALSE(report["time_constant_identified"].get<bool>());
  EXPECT_TRUE(contains(printed.str(), "only k/k_d is identified")) << printed.str();
  const Rig written = loadRig(options.out);
  EXPECT_EQ(written.droplet.drag_n_s_per_m, rig.droplet.drag_n_s_per_m);
  EXPECT_NEAR(written.droplet.forceCoefficient() / written.droplet.drag_n_s_per_m, report["mobility"].get<double>(),
              1e-9 * report["mobility"].get<double>());
}

TEST_F(IdentifyTest, TheProgramWritesARigFileWithTheIdentifiedDroplet) {
  const Case& c = cases_->front();
  const fs::path dir = testing::freshDir("identify_cli");
  const std::string rig_out = (dir / "rig-identified.yaml").string();
  const std::string report = (dir / "report.json").string();
  const auto r = testing::runFerro("identify " + c.log.string() + " --coil-lag-ms 5 --from-s 1 --out " + rig_out +
                                   " --report " + report);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "wrote " + rig_out)) << r.output;
  const Rig paper = loadRig("paper");
  const Rig identified = loadRig(rig_out);
  EXPECT_NEAR(identified.droplet.drag_n_s_per_m / (paper.droplet.drag_n_s_per_m * c.drag_scale), 1.0, 0.05);
  EXPECT_NEAR(identified.droplet.forceCoefficient() / (paper.droplet.forceCoefficient() * c.force_scale), 1.0, 0.05);
  // Everything else is the rig it started from.
  EXPECT_EQ(identified.droplet.volume_m3, paper.droplet.volume_m3);
  EXPECT_EQ(identified.camera.width_px, paper.camera.width_px);
  std::ifstream in(report);
  const nlohmann::json json = nlohmann::json::parse(in);
  for (const char* key :
       {"drag_n_s_per_m", "drag_rel_error", "force_coefficient", "force_rel_error", "time_constant_ms", "mobility",
        "residual_rms_mm", "drag_anisotropy_exponent", "written_susceptibility"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
}

TEST(IdentifyCliTest, BadLogsExitTwoNamingTheFileAndLine) {
  const fs::path dir = testing::freshDir("identify_bad");
  const std::string header = "t_s,droplet_x_mm,droplet_y_mm,i1_a,i2_a,i3_a,i4_a,i5_a\n";
  struct Bad {
    std::string name, text, expected;
  };
  for (const Bad& bad :
       {Bad{"no_column.csv", "t_s,droplet_x_mm,i1_a\n0,1,2\n", "line 1: missing column 'droplet_y_mm'"},
        Bad{"nan.csv", header + "0,1,2,0,0,0,0,0\n0.02,nan,2,0,0,0,0,0\n",
            "line 3: column 'droplet_x_mm': expected a finite number, got 'nan'"},
        Bad{"backwards.csv", header + "0.02,1,2,0,0,0,0,0\n0.01,1,2,0,0,0,0,0\n",
            "line 3: column 't_s': expected times that increase"},
        Bad{"fields.csv", header + "0,1,2,0,0,0,0\n", "line 2: expected 8 fields, got 7"},
        Bad{"short.csv", header + "0,1,2,1,0,0,0,0\n0.02,1.1,2,1,0,0,0,0\n0.04,1.2,2,1,0,0,0,0\n",
            "expected at least 20"}}) {
    const std::string file = testing::writeFile(dir / bad.name, bad.text);
    const auto r = testing::runFerro("identify " + file + " --out " + (dir / "out.yaml").string());
    EXPECT_EQ(r.exit_code, 2) << bad.name << ": " << r.output;
    EXPECT_TRUE(contains(r.output, bad.expected)) << bad.name << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir / "out.yaml")) << bad.name;
  }
  const auto missing = testing::runFerro("identify /nonexistent/log.csv");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(contains(missing.output, "/nonexistent/log.csv")) << missing.output;
  const auto bad_option = testing::runFerro("identify " + (dir / "nan.csv").string() + " --coil-lag-ms nan");
  EXPECT_EQ(bad_option.exit_code, 2) << bad_option.output;
  // The rig file written over the log it would come from: refused, the log kept.
  const std::string log = (dir / "short.csv").string();
  const auto over_log = testing::runFerro("identify " + log + " --out " + log);
  EXPECT_EQ(over_log.exit_code, 2) << over_log.output;
  EXPECT_TRUE(contains(over_log.output, "is the log it would be made from")) << over_log.output;
  EXPECT_EQ(testing::lines(log).front(), "t_s,droplet_x_mm,droplet_y_mm,i1_a,i2_a,i3_a,i4_a,i5_a")
      << "the log was written over";
}

TEST(IdentifyCliTest, HelpListsTheOptions) {
  const auto r = testing::runFerro("identify --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option :
       {"--rig", "--out", "--report", "--from-s", "--coil-lag-ms", "--per-coil-gains", "--disturbance-window-s",
        "--no-difference", "--drag-anisotropy", "--max-time-constant-error"}) {
    EXPECT_TRUE(contains(r.output, option)) << option;
  }
}

}  // namespace
}  // namespace ferro::app
