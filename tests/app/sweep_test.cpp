// ferro study --sweep: the sweep file, the scenario copies with the varied values, results.csv's
// columns, the degradation report, resuming, and the Slurm executor's files and script (run here
// by a stand-in sbatch that runs the array's tasks one after another).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/test_support.hpp"
#include "ferro/app/controller_settings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/study.hpp"
#include "ferro/app/sweep.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

using testing::contains;
using testing::readAll;

namespace fs = std::filesystem;

const char* const kTinyCircle = R"(name: tiny-circle
duration_s: 1.0
settle_s: 0.5
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 7}
)";

void expectSweepRefused(const fs::path& dir, const std::string& text, const std::string& key,
                        const std::string& expected) {
  const std::string file = testing::writeFile(dir / "bad-sweep.yaml", text);
  try {
    loadSweep(file);
    ADD_FAILURE() << "accepted " << text;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_TRUE(contains(e.what(), expected)) << e.what();
  }
}

TEST(SweepFileTest, ReadsScenariosControllersSeedsSettingsAndTheKeysInOrder) {
  const fs::path dir = testing::freshDir("sweep_file");
  const SweepSpec spec = loadSweep(testing::writeFile(dir / "sweep.yaml", R"(scenarios: [a.yaml, b.yaml]
controllers: [pid]
seeds: 4
settings: [x.yaml, y.yaml]
vary:
  plant.calibration_error: [0.0, 0.05, 0.1]
  plant.true_rig.coils.angles_deg: [[0, 72, 144, 216, 288], [1, 73, 142, 217, 289]]
)"));
  EXPECT_EQ(spec.scenario_files, (std::vector<std::string>{"a.yaml", "b.yaml"}));
  EXPECT_EQ(spec.controllers, std::vector<std::string>{"pid"});
  EXPECT_EQ(spec.seeds, 4);
  EXPECT_EQ(spec.settings_files, (std::vector<std::string>{"x.yaml", "y.yaml"}));
  ASSERT_EQ(spec.vary.size(), 2u);
  EXPECT_EQ(spec.vary[0].key, "plant.calibration_error");
  EXPECT_EQ(valueText(spec.vary[0].values[1]), "0.05");
  EXPECT_EQ(valueText(spec.vary[1].values[1]), "[1, 73, 142, 217, 289]");
  EXPECT_EQ(combinationCount(spec.vary), 6);
  // The last key varies fastest.
  EXPECT_EQ(combination(spec.vary, 0), (std::vector<std::size_t>{0, 0}));
  EXPECT_EQ(combination(spec.vary, 1), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(combination(spec.vary, 5), (std::vector<std::size_t>{2, 1}));
}

TEST(SweepFileTest, BadSweepsAreRefusedNamingTheKey) {
  const fs::path dir = testing::freshDir("sweep_bad");
  expectSweepRefused(dir, "controllers: [nmpc]\n", "scenarios", "missing");
  expectSweepRefused(dir, "scenarios: []\n", "scenarios", "at least one");
  expectSweepRefused(dir, "scenarios: [a.yaml]\ncontrollers: [mpc]\n", "controllers", "unknown controller 'mpc'");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nseeds: 0\n", "seeds", "expected");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nvary: {plant.calibration_error: []}\n", "vary.plant.calibration_error",
                     "expected 1 to");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nvary: {plant.calibration_error: 0.1}\n", "vary.plant.calibration_error",
                     "expected a list");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nvary: {plant.seed: [1, 1]}\n", "vary.plant.seed", "gives 1 twice");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nvary: {'plant..seed': [1]}\n", "vary.plant..seed", "dotted path");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nvary: {name: [x, y]}\n", "vary.name", "filed under");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nvary: {}\n", "vary", "at least one key");
  expectSweepRefused(dir, "scenarios: [a.yaml]\nsede: 3\n", "sede", "did you mean 'seeds'");
  // 10 x 10 x 10 x 2 controllers x 6 seeds: 12 000 runs.
  expectSweepRefused(dir,
                     "scenarios: [a.yaml]\nseeds: 6\nvary:\n  plant.seed: [1,2,3,4,5,6,7,8,9,10]\n"
                     "  plant.calibration_error: [0,0.01,0.02,0.03,0.04,0.05,0.06,0.07,0.08,0.09]\n"
                     "  plant.latency_cycles: [0,1,2,3,4,5,6,7,8,9]\n",
                     "vary", "more than 10000");
}

TEST(SweepFileTest, AValueGoesIntoTheScenarioAtItsPathMakingTheMapsOnTheWay) {
  const YAML::Node value = YAML::Load("1.6e-3");
  const Scenario with = parseScenario(withValue(kTinyCircle, "plant.true_rig.droplet.drag_n_s_per_m", value), "w.yaml");
  EXPECT_DOUBLE_EQ(with.plant_rig.droplet.drag_n_s_per_m, 1.6e-3);
  EXPECT_EQ(with.plant.seed, 7u);  // the rest of the section stays
  const Scenario seeded = parseScenario(withValue(kTinyCircle, "plant.seed", YAML::Load("9")), "s.yaml");
  EXPECT_EQ(seeded.plant.seed, 9u);
  try {
    withValue(kTinyCircle, "duration_s.x", value);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "duration_s is not a mapping")) << e.what();
  }
}

TEST(SweepFileTest, EveryShippedSweepMakesOnlyValidScenarios) {
  const fs::path root(FERRO_SOURCE_DIR);
  int sweeps = 0;
  for (const auto& entry : fs::directory_iterator(root / "scenarios/sweeps")) {
    if (entry.path().extension() != ".yaml") continue;
    ++sweeps;
    const SweepSpec spec = loadSweep(entry.path().string());
    for (const std::string& settings : spec.settings_files) {
      EXPECT_NO_THROW(loadControllerSettings((root / settings).string())) << entry.path() << ": " << settings;
    }
    for (const std::string& file : spec.scenario_files) {
      // The sweep's paths are the repository root's, as its command line runs it.
      const fs::path scenario = root / file;
      ASSERT_TRUE(fs::is_regular_file(scenario)) << entry.path() << ": " << file;
      for (long v = 0; v < combinationCount(spec.vary); ++v) {
        std::string text = readAll(scenario);
        const std::vector<std::size_t> at = combination(spec.vary, v);
        for (std::size_t k = 0; k < spec.vary.size(); ++k)
          text = withValue(text, spec.vary[k].key, spec.vary[k].values[at[k]]);
        EXPECT_NO_THROW(parseScenario(text, scenario.string())) << entry.path() << " case " << v;
      }
    }
  }
  EXPECT_GE(sweeps, 2);
}

StudyOptions tinySweep(const fs::path& dir) {
  StudyOptions options;
  options.scenario_files = {testing::writeFile(dir / "tiny-circle.yaml", kTinyCircle)};
  options.controllers = {"nmpc", "pid"};
  options.seeds = 1;
  options.jobs = 2;
  options.camera = false;
  options.out_dir = (dir / "study").string();
  options.ferro_binary = FERRO_BINARY;
  options.plot_script.clear();
  options.sweep_file = "tiny-sweep.yaml";
  options.vary = {{"plant.true_rig.droplet.drag_n_s_per_m", {YAML::Load("0.5e-3"), YAML::Load("2.0e-3")}},
                  {"plant.calibration_error", {YAML::Load("0.0"), YAML::Load("0.1")}}};
  options.resume = true;
  return options;
}

TEST(SweepTest, EveryCombinationRunsWithItsValuesInResultsCsvAndTheReport) {
  const fs::path dir = testing::freshDir("sweep_run");
  const StudyOptions options = tinySweep(dir);
  const StudyResult result = runStudy(options);
  ASSERT_EQ(result.runs.size(), 8u);  // 4 combinations x 2 controllers x 1 seed
  ASSERT_EQ(result.cases.size(), 4u);
  EXPECT_EQ(result.failed(), 0);
  // Each case's scenario copy holds its values; the plant got them.
  EXPECT_EQ(result.cases[1].values, (std::vector<std::string>{"0.5e-3", "0.1"}));
  EXPECT_DOUBLE_EQ(result.scenarios[2].plant_rig.droplet.drag_n_s_per_m, 2.0e-3);
  EXPECT_DOUBLE_EQ(result.scenarios[1].plant.calibration_error, 0.1);
  EXPECT_TRUE(contains(readAll(result.cases[3].file), "calibration_error: 0.1"));
  EXPECT_EQ(result.runs[0].dir, "runs/tiny-circle/v000/nmpc-seed7");

  const std::vector<std::string> csv = testing::lines(fs::path(options.out_dir) / "results.csv");
  ASSERT_EQ(csv.size(), 9u);
  EXPECT_TRUE(contains(csv[0], ",plant.true_rig.droplet.drag_n_s_per_m,plant.calibration_error")) << csv[0];
  EXPECT_TRUE(contains(csv[1], "tiny-circle,nmpc,7,completed")) << csv[1];
  EXPECT_TRUE(contains(csv[1], ",0.5e-3,0.0")) << csv[1];

  // The true drag reached the plant: the same controller tracks otherwise.
  const auto rms = [&](std::size_t run) { return result.runs[run].summary["droplet_error_mm"]["rms"].get<double>(); };
  EXPECT_NE(rms(4), rms(0));  // nmpc, drag 2e-3 against 0.5e-3, no calibration error
  EXPECT_NE(rms(5), rms(1));  // pid

  const std::string report = readAll(fs::path(options.out_dir) / "report.md");
  EXPECT_TRUE(contains(report, "## Degradation with each varied key")) << report;
  EXPECT_TRUE(contains(report, "### tiny-circle against `plant.calibration_error`")) << report;
  EXPECT_TRUE(contains(report, "| 2.0e-3 | 2/2 |")) << report;
  EXPECT_TRUE(contains(report, "nmpc succeeds at every value")) << report;
}

TEST(SweepTest, RunningItAgainKeepsTheFinishedRunsAndRunsTheRest) {
  const fs::path dir = testing::freshDir("sweep_resume");
  StudyOptions options = tinySweep(dir);
  options.vary.resize(1);
  const StudyResult first = runStudy(options);
  ASSERT_EQ(first.runs.size(), 4u);
  const fs::path lost = fs::path(options.out_dir) / first.runs[1].dir;
  const std::string kept_log = readAll(fs::path(options.out_dir) / first.runs[0].dir / "log.csv");
  // A run cut off before its exit code was written, and one whose summary is half there.
  fs::remove(lost / "exit_code");
  std::ofstream(fs::path(options.out_dir) / first.runs[2].dir / "summary.json") << "{\"stop\": ";
  std::ofstream(fs::path(options.out_dir) / first.runs[0].dir / "log.csv", std::ios::app) << "# kept\n";
  // And one a signal stopped: a summary and an exit code, but not the run's end.
  const fs::path stopped = fs::path(options.out_dir) / first.runs[3].dir / "summary.json";
  std::string text = readAll(stopped);
  text.replace(text.find("\"stop\": \"completed\""), std::string("\"stop\": \"completed\"").size(),
               "\"stop\": \"signal\"");
  std::ofstream(stopped) << text;

  const StudyResult second = runStudy(options);
  EXPECT_EQ(second.failed(), 0);
  EXPECT_TRUE(second.runs[0].reused);
  EXPECT_FALSE(second.runs[1].reused);
  EXPECT_FALSE(second.runs[2].reused);
  EXPECT_FALSE(second.runs[3].reused);
  EXPECT_EQ(readAll(fs::path(options.out_dir) / first.runs[0].dir / "log.csv"), kept_log + "# kept\n");
  EXPECT_EQ(second.runs[1].summary["droplet_error_mm"], first.runs[1].summary["droplet_error_mm"]);

  // Another value in a scenario's copy is another run; the other copy's runs are kept.
  options.vary[0].values = {YAML::Load("0.6e-3"), YAML::Load("2.0e-3")};
  const StudyResult third = runStudy(options);
  for (const StudyRun& run : third.runs) EXPECT_EQ(run.reused, run.dir.find("/v001/") != std::string::npos) << run.dir;
}

TEST(SweepTest, AValueThatMakesAScenarioInvalidIsRefusedBeforeAnythingRuns) {
  const fs::path dir = testing::freshDir("sweep_invalid");
  StudyOptions options = tinySweep(dir);
  options.vary = {{"plant.calibration_error", {YAML::Load("0.0"), YAML::Load("0.9")}}};
  try {
    runStudy(options);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "tiny-sweep.yaml: vary: tiny-circle [plant.calibration_error=0.9]")) << e.what();
    EXPECT_TRUE(contains(e.what(), "plant.calibration_error': expected a number in [0, 0.5]")) << e.what();
  }
  EXPECT_FALSE(fs::exists(fs::path(options.out_dir) / "runs/tiny-circle/v000/nmpc-seed7/exit_code"));
}

/// A stand-in for sbatch: prints a job id, then runs the script's array tasks one by one (as
/// Slurm would, with SLURM_ARRAY_TASK_ID set) — the script itself is what is under test.
std::string fakeSbatch(const fs::path& dir, int skip_task) {
  const std::string path = testing::writeFile(dir / "sbatch",
                                              "#!/bin/bash\nset -eu\nscript=${@: -1}\n"
                                              "last=$(sed -n 's/^#SBATCH --array=0-//p' \"$script\")\n"
                                              "for t in $(seq 0 \"$last\"); do\n"
                                              "  [ \"$t\" = " +
                                                  std::to_string(skip_task) +
                                                  " ] && continue\n"
                                                  "  SLURM_ARRAY_TASK_ID=$t bash \"$script\" || true\n"
                                                  "done\necho 4242\n");
  fs::permissions(path, fs::perms::owner_exec, fs::perm_options::add);
  return path;
}

TEST(SweepSlurmTest, DryRunWritesTheManifestAndScriptOfTheRunsNotFinished) {
  const fs::path dir = testing::freshDir("sweep_dry_run");
  StudyOptions options = tinySweep(dir);
  options.executor = StudyExecutor::kSlurm;
  options.dry_run = true;
  const StudyResult result = runStudy(options);
  EXPECT_TRUE(result.slurm_job.empty());
  const std::vector<std::string> manifest = testing::lines(fs::path(options.out_dir) / "slurm/manifest.tsv");
  ASSERT_EQ(manifest.size(), 8u);
  EXPECT_TRUE(
      contains(manifest[0], "0\t" + fs::absolute(options.out_dir).string() + "/runs/tiny-circle/v000/nmpc-seed7\t"))
      << manifest[0];
  EXPECT_TRUE(contains(manifest[0], " sim " + (fs::path(options.out_dir) / "scenarios/tiny-circle/v000.yaml").string()))
      << manifest[0];
  const std::string script = readAll(fs::path(options.out_dir) / "slurm/study.sbatch");
  EXPECT_TRUE(contains(script, "#SBATCH --array=0-7\n")) << script;
  EXPECT_TRUE(contains(script, "cd " + fs::current_path().string())) << script;
  EXPECT_TRUE(fs::exists(fs::path(options.out_dir) / "study.json"));
  // Nothing ran: collecting now lists every run as missing.
  StudyOptions presentation;
  const StudyResult collected = collectStudy(options.out_dir, presentation);
  EXPECT_EQ(collected.missing(), 8);
  EXPECT_TRUE(contains(readAll(fs::path(options.out_dir) / "report.md"), "never ran"));
}

TEST(SweepSlurmTest, TheArrayTasksRunTheRunsAndCollectGivesTheLocalExecutorsResults) {
  const fs::path dir = testing::freshDir("sweep_slurm");
  StudyOptions local = tinySweep(dir);
  local.out_dir = (dir / "local").string();
  const StudyResult here = runStudy(local);

  StudyOptions slurm = tinySweep(dir);
  slurm.executor = StudyExecutor::kSlurm;
  slurm.sbatch = fakeSbatch(dir, 5);  // task 5 is lost on the way
  const StudyResult submitted = runStudy(slurm);
  EXPECT_EQ(submitted.slurm_job, "4242");
  EXPECT_EQ(readAll(fs::path(slurm.out_dir) / "slurm/job_id"), "4242\n");

  StudyOptions presentation;
  const StudyResult collected = collectStudy(slurm.out_dir, presentation);
  ASSERT_EQ(collected.runs.size(), 8u);
  EXPECT_EQ(collected.missing(), 1);
  EXPECT_EQ(collected.runs[5].outcome, RunOutcome::kNotRun);
  for (std::size_t i = 0; i < collected.runs.size(); ++i) {
    if (i == 5) continue;
    EXPECT_EQ(collected.runs[i].outcome, RunOutcome::kCompleted) << collected.runs[i].message;
    // The same run on another executor is the same run (the budget is virtual).
    EXPECT_EQ(collected.runs[i].summary["droplet_error_mm"], here.runs[i].summary["droplet_error_mm"]) << i;
  }
  const std::string report = readAll(fs::path(slurm.out_dir) / "report.md");
  EXPECT_TRUE(contains(report, "runs/tiny-circle/v002/pid-seed7")) << report;  // listed as missing
  // The lost run is a failure only one combination has: the pair table shows where.
  EXPECT_TRUE(contains(report,
                       "#### tiny-circle: success by `plant.true_rig.droplet.drag_n_s_per_m` (rows) and "
                       "`plant.calibration_error` (columns)"))
      << report;
  EXPECT_TRUE(contains(report, "| 2.0e-3 | **0/1** | 1/1 |")) << report;
  EXPECT_TRUE(contains(report,
                       "pid breaks (fewer than half succeed) at plant.true_rig.droplet.drag_n_s_per_m = 2.0e-3 "
                       "with plant.calibration_error = 0.0."))
      << report;

  // Submitted again, only the lost run goes into the array.
  slurm.sbatch = fakeSbatch(dir, -1);
  const StudyResult again = runStudy(slurm);
  EXPECT_EQ(testing::lines(fs::path(slurm.out_dir) / "slurm/manifest.tsv").size(), 1u);
  EXPECT_EQ(collectStudy(slurm.out_dir, presentation).missing(), 0);
}

TEST(SweepSlurmTest, AStudyFolderWithASpaceInItsNameRunsOnSlurmAsAnyOther) {
  const fs::path dir = testing::freshDir("sweep slurm spaced");
  StudyOptions options = tinySweep(dir);
  options.vary.resize(1);
  options.controllers = {"pid"};
  options.executor = StudyExecutor::kSlurm;
  options.sbatch = fakeSbatch(dir, -1);
  runStudy(options);
  StudyOptions presentation;
  const StudyResult collected = collectStudy(options.out_dir, presentation);
  EXPECT_EQ(collected.missing(), 0);
  EXPECT_EQ(collected.failed(), 0);
  EXPECT_TRUE(fs::exists(fs::path(options.out_dir) / "runs/tiny-circle/v001/pid-seed7/exit_code"));
}

TEST(SweepSlurmTest, AnSbatchThatFailsSaysWhatItSaid) {
  const fs::path dir = testing::freshDir("sweep_sbatch_fails");
  StudyOptions options = tinySweep(dir);
  options.executor = StudyExecutor::kSlurm;
  options.sbatch =
      testing::writeFile(dir / "sbatch", "#!/bin/sh\necho 'sbatch: error: invalid partition' >&2\nexit 1\n");
  fs::permissions(options.sbatch, fs::perms::owner_exec, fs::perm_options::add);
  try {
    runStudy(options);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "invalid partition")) << e.what();
    EXPECT_TRUE(contains(e.what(), "--dry-run")) << e.what();
  }
  options.sbatch = "no-such-sbatch-here";
  try {
    runStudy(options);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "not found on PATH")) << e.what();
  }
}

TEST(SweepSlurmTest, APlanWithMoreRunsThanAStudyMakesIsRefused) {
  const fs::path dir = testing::freshDir("sweep_collect_too_many");
  StudyOptions options = tinySweep(dir);
  options.executor = StudyExecutor::kSlurm;
  options.dry_run = true;
  runStudy(options);
  // The plan as written, its runs repeated past the bound.
  nlohmann::json plan = nlohmann::json::parse(readAll(fs::path(options.out_dir) / "study.json"));
  const nlohmann::json run = plan["runs"][0];
  plan["runs"] = nlohmann::json::array();
  for (int i = 0; i <= 10000; ++i) plan["runs"].push_back(run);
  std::ofstream(fs::path(options.out_dir) / "study.json") << plan.dump();
  StudyOptions presentation;
  try {
    collectStudy(options.out_dir, presentation);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "more than 10000 runs")) << e.what();
  }
}

TEST(SweepSlurmTest, CollectingAFolderWithoutAStudyIsRefused) {
  const fs::path dir = testing::freshDir("sweep_collect_none");
  StudyOptions presentation;
  EXPECT_THROW(collectStudy(dir.string(), presentation), InputError);
  std::ofstream(dir / "study.json") << "{\"runs\": 3}";
  try {
    collectStudy(dir.string(), presentation);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "not a study's plan")) << e.what();
  }
}

TEST(SweepCliTest, TheSweepFileSaysWhatItRunsAndOptionsThatWouldContradictItAreRefused) {
  const fs::path dir = testing::freshDir("sweep_cli");
  testing::writeFile(dir / "tiny-circle.yaml", kTinyCircle);
  const std::string sweep = testing::writeFile(
      dir / "sweep.yaml", "scenarios: [" + (dir / "tiny-circle.yaml").string() +
                              "]\ncontrollers: [pid]\nvary: {plant.calibration_error: [0.0, 0.02]}\n");
  const std::string out = (dir / "out").string();
  for (const std::string& extra :
       std::vector<std::string>{"--seeds 2", "--controllers nmpc", (dir / "tiny-circle.yaml").string()}) {
    const testing::ProcessResult refused = testing::runFerro("study --sweep " + sweep + " --out " + out + " " + extra);
    EXPECT_EQ(refused.exit_code, 2) << refused.output;
    EXPECT_TRUE(contains(refused.output, "and --sweep: the sweep file says it")) << refused.output;
  }
  const std::string lost =
      testing::writeFile(dir / "lost.yaml", "scenarios: [" + (dir / "no-such.yaml").string() + "]\n");
  const testing::ProcessResult missing = testing::runFerro("study --sweep " + lost + " --out " + out);
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_TRUE(contains(missing.output, "lost.yaml: scenarios: ")) << missing.output;
  EXPECT_TRUE(contains(missing.output, "no-such.yaml: cannot open the file")) << missing.output;
  const testing::ProcessResult dry = testing::runFerro("study --sweep " + sweep + " --out " + out + " --dry-run");
  EXPECT_EQ(dry.exit_code, 2) << dry.output;
  EXPECT_TRUE(contains(dry.output, "it needs --executor slurm")) << dry.output;

  const testing::ProcessResult written =
      testing::runFerro("study --sweep " + sweep + " --out " + out + " --executor slurm --dry-run --no-camera");
  EXPECT_EQ(written.exit_code, 0) << written.output;
  EXPECT_TRUE(contains(written.output, "(2 array tasks, 0 runs kept) without submitting it")) << written.output;
  // A report of runs that have not finished is no success.
  const testing::ProcessResult partial = testing::runFerro("study --collect " + out + " --no-plots");
  EXPECT_EQ(partial.exit_code, 1) << partial.output;
  EXPECT_TRUE(contains(partial.output, "2 runs missing (not finished)")) << partial.output;

  const testing::ProcessResult local =
      testing::runFerro("study --sweep " + sweep + " --out " + out + " --no-camera --no-plots");
  EXPECT_EQ(local.exit_code, 0) << local.output;
  const testing::ProcessResult whole = testing::runFerro("study --collect " + out + " --no-plots");
  EXPECT_EQ(whole.exit_code, 0) << whole.output;
  EXPECT_TRUE(contains(whole.output, "collected 2 of 2 runs")) << whole.output;
}

}  // namespace
}  // namespace ferro::app
