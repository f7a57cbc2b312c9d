// ferro study: the runs in parallel child processes, results.csv, report.md, the plots, failed
// runs, and bad arguments.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/test_support.hpp"
#include "ferro/app/provenance.hpp"
#include "ferro/app/study.hpp"
#include "ferro/app/study_report.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

using testing::contains;
using testing::readAll;

namespace fs = std::filesystem;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

const char* const kTinyCircle = R"(name: tiny-circle
rig: paper
duration_s: 1.5
settle_s: 0.5
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 7, camera_noise_mm: 0.05, latency_cycles: 1}
)";

StudyOptions tinyStudy(const fs::path& dir) {
  StudyOptions options;
  options.scenario_files = {testing::writeFile(dir / "tiny-circle.yaml", kTinyCircle)};
  options.seeds = 2;
  options.jobs = 2;
  options.out_dir = (dir / "study").string();
  options.ferro_binary = FERRO_BINARY;
  options.plot_script = std::string(FERRO_SOURCE_DIR) + "/scripts/plot_study.py";
  options.command_line = "ferro study tiny-circle.yaml --seeds 2";
  return options;
}

TEST(StudyTest, TinyScenarioTwoSeedsBothControllersWritesTheResultsReportAndPlots) {
  const fs::path dir = testing::freshDir("study_tiny");
  StudyOptions options = tinyStudy(dir);
  std::ostringstream progress;
  options.progress = &progress;
  const StudyResult result = runStudy(options);

  ASSERT_EQ(result.runs.size(), 4u);
  EXPECT_EQ(result.failed(), 0);
  for (const StudyRun& run : result.runs) {
    EXPECT_EQ(run.outcome, RunOutcome::kCompleted) << run.dir << ": " << run.message;
    EXPECT_TRUE(fs::is_regular_file(fs::path(options.out_dir) / run.dir / "log.csv")) << run.dir;
  }
  // Seeds are the scenario's and the one after it, for both controllers.
  EXPECT_EQ(result.runs[0].seed, 7u);
  EXPECT_EQ(result.runs[1].seed, 8u);
  EXPECT_EQ(result.runs[2].controller, "pid");
  EXPECT_EQ(result.runs[0].summary["seed"], 7);
  EXPECT_EQ(result.runs[1].summary["seed"], 8);
  EXPECT_NE(result.runs[0].summary["droplet_error_mm"]["rms"], result.runs[1].summary["droplet_error_mm"]["rms"]);
  EXPECT_TRUE(contains(progress.str(), "study [4/4] tiny-circle")) << progress.str();

  const std::vector<std::string> csv = lines(readAll(fs::path(options.out_dir) / "results.csv"));
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[0].rfind("scenario,controller,seed,outcome,message,duration_s,cycles,droplet_rms_mm", 0), 0u) << csv[0];
  EXPECT_TRUE(contains(csv[0], "current_limit_a")) << csv[0];
  EXPECT_EQ(csv[1].rfind("tiny-circle,nmpc,7,completed,,1.5,75,", 0), 0u) << csv[1];
  EXPECT_EQ(csv[4].rfind("tiny-circle,pid,8,completed,", 0), 0u) << csv[4];

  const std::string report = readAll(fs::path(options.out_dir) / "report.md");
  EXPECT_TRUE(contains(report, "`ferro study tiny-circle.yaml --seeds 2`")) << report;
  EXPECT_TRUE(contains(report, "| scenario | controller | runs | droplet error rms [mm]")) << report;
  EXPECT_TRUE(contains(report, "| tiny-circle | nmpc | 2/2 | ")) << report;
  EXPECT_TRUE(contains(report, "| tiny-circle | pid | 2/2 | ")) << report;
  EXPECT_TRUE(contains(report, " ± ")) << report;  // the spread over two seeds
  EXPECT_TRUE(contains(report, "Where the NMPC beats the PID baseline")) << report;
  // One scenario, which the NMPC wins (a tiny circle is within both controllers' reach).
  EXPECT_TRUE(contains(report, "lower rms error in 1 scenario, the PID baseline in 0.")) << report;
  EXPECT_FALSE(contains(report, "Ball transport")) << report;
  EXPECT_TRUE(contains(report, std::string("ferro ") + ferroVersion())) << report;
  EXPECT_TRUE(contains(report, "Solver budget: virtual")) << report;
  EXPECT_TRUE(contains(report, "Fallbacks (summed over the runs): cycles whose solve failed")) << report;
  for (const StudyRun& run : result.runs) EXPECT_EQ(run.summary["budget"]["mode"], "virtual");

  EXPECT_TRUE(result.plot_problem.empty()) << result.plot_problem;
  for (const char* plot : {"tiny-circle-path.png", "tiny-circle-error.png", "tiny-circle-currents.png",
                           "tiny-circle-solve.png", "study-errors.png"}) {
    const fs::path file = fs::path(options.out_dir) / "plots" / plot;
    EXPECT_TRUE(fs::is_regular_file(file) && fs::file_size(file) > 1000) << plot;
    EXPECT_TRUE(contains(report, std::string("plots/") + plot)) << plot;
  }
}

TEST(StudyTest, RunsThatFailAreReportedNotFatal) {
  const fs::path dir = testing::freshDir("study_failing");
  StudyOptions options = tinyStudy(dir);
  options.ferro_binary = "/bin/false";  // every run exits 1 without a summary
  options.plot_script.clear();
  const StudyResult result = runStudy(options);
  ASSERT_EQ(result.runs.size(), 4u);
  EXPECT_EQ(result.failed(), 4);
  for (const StudyRun& run : result.runs) {
    EXPECT_EQ(run.outcome, RunOutcome::kFailed);
    EXPECT_TRUE(contains(run.message, "exit code 1")) << run.message;
  }
  const std::vector<std::string> csv = lines(readAll(fs::path(options.out_dir) / "results.csv"));
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[1].rfind("tiny-circle,nmpc,7,failed,", 0), 0u) << csv[1];
  const std::string report = readAll(fs::path(options.out_dir) / "report.md");
  EXPECT_TRUE(contains(report, "| tiny-circle | nmpc | 0/2 | n/a")) << report;
  EXPECT_TRUE(contains(report, "Runs that failed, stopped early or are missing")) << report;
  EXPECT_TRUE(contains(report, "tiny-circle, pid, seed 8: failed")) << report;
}

TEST(StudyTest, TheDefaultScenariosArePaperThenFastHardAndTransport) {
  const fs::path dir = testing::freshDir("study_defaults");
  for (const char* name : {"transport-a.yaml", "hard-b.yaml", "paper-z.yaml", "paper-a.yaml", "fast-c.yaml",
                           "other.yaml", "paper-notes.txt"}) {
    testing::writeFile(dir / name, "");
  }
  std::vector<std::string> names;
  for (const std::string& file : studyScenarioFiles(dir.string())) names.push_back(fs::path(file).filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"paper-a.yaml", "paper-z.yaml", "fast-c.yaml", "hard-b.yaml",
                                             "transport-a.yaml"}));
  EXPECT_THROW(studyScenarioFiles((dir / "missing").string()), InputError);
}

TEST(StudyTest, BadOptionsAreRejectedBeforeAnythingRuns) {
  const fs::path dir = testing::freshDir("study_bad");
  StudyOptions options = tinyStudy(dir);
  options.seeds = 0;
  EXPECT_THROW(runStudy(options), InputError);
  options = tinyStudy(dir);
  options.controllers = {"nmpc", "magic"};
  EXPECT_THROW(runStudy(options), InputError);
  options = tinyStudy(dir);
  options.controllers = {"pid", "pid"};
  EXPECT_THROW(runStudy(options), InputError);
  options = tinyStudy(dir);
  options.jobs = 0;
  EXPECT_THROW(runStudy(options), InputError);
  options = tinyStudy(dir);
  options.scenario_files.push_back(options.scenario_files.front());  // the same name twice
  EXPECT_THROW(runStudy(options), InputError);
  EXPECT_FALSE(fs::exists(dir / "study"));
}

TEST(StudyReportTest, ThePapersFiguresBelongToThePapersScenarios) {
  const std::string root = std::string(FERRO_SOURCE_DIR) + "/scenarios/";
  const std::optional<PaperFigure> none = paperFigure(loadScenario(root + "paper-circle-w02-none.yaml"));
  ASSERT_TRUE(none);
  EXPECT_EQ(none->metric, "droplet_error_mm");
  EXPECT_DOUBLE_EQ(none->error_mm, 0.6);
  const std::optional<PaperFigure> deformed = paperFigure(loadScenario(root + "paper-circle-w04-tangential.yaml"));
  ASSERT_TRUE(deformed);
  EXPECT_DOUBLE_EQ(deformed->error_mm, 0.9);
  EXPECT_FALSE(paperFigure(loadScenario(root + "fast-circle-w08-none.yaml")));
}

TEST(StudyReportTest, AWallClockStudyOnAnOverloadedMachineIsWarnedAbout) {
  StudyResult result;
  StudyOptions options;
  options.budget = mpc::BudgetMode::kWall;
  StudyEnvironment environment;
  environment.cores = 2;
  environment.load_max = 1.9;
  EXPECT_FALSE(contains(studyReport(result, options, environment), "Warning"));
  EXPECT_TRUE(contains(studyReport(result, options, environment), "Solver budget: wall clock"));
  environment.load_max = 3.4;
  const std::string loaded = studyReport(result, options, environment);
  EXPECT_TRUE(contains(loaded, "**Warning: the load average reached 3.40 on 2 cores**")) << loaded;
  options.budget = mpc::BudgetMode::kVirtual;
  EXPECT_FALSE(contains(studyReport(result, options, environment), "Warning"));
}

TEST(StudyReportTest, NamesThePlantProfileOfTheRuns) {
  StudyResult result;
  result.scenarios.push_back(parseScenario(kTinyCircle, "tiny-circle.yaml"));
  StudyOptions options;
  const StudyEnvironment environment;
  const std::string own = studyReport(result, options, environment);
  EXPECT_TRUE(
      contains(own, "Plant profile: each scenario's own `plant.profile` (docs/plant.md): ideal for tiny-circle."))
      << own;
  options.profile = PlantProfile::kIdeal;
  const std::string given = studyReport(result, options, environment);
  EXPECT_TRUE(contains(given, "Plant profile: ideal (`--profile ideal`) for every run")) << given;
}

TEST(StudyReportTest, SpreadIsTheMeanAndSampleDeviationOfTheFiniteValues) {
  const Spread s = spreadOf({1.0, 2.0, 3.0, std::nan("")});
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.stddev, 1.0);
  EXPECT_EQ(spreadOf({}).count, 0);
  EXPECT_DOUBLE_EQ(spreadOf({5.0}).stddev, 0.0);
}

TEST(StudyCliTest, BadArgumentsExitTwoWithAMessage) {
  const fs::path dir = testing::freshDir("study_cli_bad");
  const std::string scenario = testing::writeFile(dir / "tiny-circle.yaml", kTinyCircle);
  const std::string out = " --out " + (dir / "out").string();
  struct Case {
    std::string args, says;
  };
  for (const Case& c :
       {Case{"--seeds 0", "--seeds"}, Case{"--controllers nmpc,magic", "magic"}, Case{"--jobs 0", "--jobs"},
        Case{"--seeds many", "--seeds"}, Case{"--profile realistic", "--profile"}}) {
    const auto r = testing::runFerro("study " + scenario + " " + c.args + out);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.output;
    EXPECT_TRUE(contains(r.output, c.says)) << c.args << ": " << r.output;
  }
  const auto missing = testing::runFerro("study /nonexistent/x.yaml" + out);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(contains(missing.output, "/nonexistent/x.yaml")) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(StudyCliTest, ControllersAreCheckedByTheParserAndTakeOneArgument) {
  const fs::path dir = testing::freshDir("study_cli_controllers");
  const std::string out = " --out " + (dir / "out").string();
  const auto unknown = testing::runFerro("study --controllers pid,magic /nonexistent/x.yaml" + out);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(contains(unknown.output, "--controllers: magic not in {nmpc,pid}")) << unknown.output;
  // The scenario after --controllers' one argument stays a scenario (here one that is missing).
  const auto after = testing::runFerro("study --controllers pid /nonexistent/x.yaml" + out);
  EXPECT_EQ(after.exit_code, 2);
  EXPECT_TRUE(contains(after.output, "/nonexistent/x.yaml: cannot open the file")) << after.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace ferro::app
