#pragma once
// `ferro study` (design §8, §9): NMPC against the PID baseline, every scenario × controller ×
// seed, each run a `ferro sim` child process (Ipopt is not thread-safe), several at once. It
// writes DIR/results.csv (one row per run), DIR/plots/*.png (scripts/plot_study.py) and
// DIR/report.md (study_report.hpp); each run keeps its log and summary under
// DIR/runs/<scenario>/<controller>-seed<N>/.
//
// A run that cannot be done (a controller without the scenario's task, a crash) is a failed
// run in the results and the report, not the end of the study.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ferro/app/scenario.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/mpc/nmpc_settings.hpp"

namespace ferro::app {

struct StudyOptions {
  /// Scenario files, in this order.
  std::vector<std::string> scenario_files;
  std::vector<std::string> controllers{"nmpc", "pid"};
  /// Seeds per scenario and controller: the scenario's plant.seed and the K - 1 after it, so
  /// that the first run of a study is the scenario's own `ferro sim`.
  int seeds = 3;
  std::string out_dir = "runs/study";
  /// Runs at once.
  int jobs = 1;
  /// The `ferro` program each run executes (`ferro sim ...`).
  std::string ferro_binary;
  /// Passed to every run as --settings; empty for the defaults.
  std::string settings_file;
  /// Close the loop through the camera (without: --no-camera).
  bool camera = true;
  /// Passed to every run as --budget.
  mpc::BudgetMode budget = mpc::BudgetMode::kVirtual;
  /// Passed to every run as --profile, replacing the scenarios' plant.profile; none: each
  /// scenario's own.
  std::optional<PlantProfile> profile;
  /// The plot script and the Python that runs it (a path, or a name looked up on PATH); an
  /// empty script: no plots. The default is the interpreter of Debian's python3-matplotlib
  /// (scripts/setup.sh), which a python3 earlier on PATH (pyenv, a venv) may lack.
  std::string plot_script;
  std::string python = "/usr/bin/python3";
  /// How the study was asked for, quoted in the report so that it can be run again.
  std::string command_line;
  /// One line per finished run; null for silence.
  std::ostream* progress = nullptr;
  /// Stops the running runs cleanly and starts no more; the report covers what ran.
  const hardware::StopSignal* stop = nullptr;
};

/// How a run ended: ran to its end; stopped early by an interlock (its summary still counts);
/// failed (no summary: it could not run or crashed); not run (the study was stopped first).
enum class RunOutcome { kCompleted, kStopped, kFailed, kNotRun };
const char* toString(RunOutcome outcome);

struct StudyRun {
  std::size_t scenario = 0;  // index into StudyResult::scenarios
  std::string controller;
  std::uint64_t seed = 0;
  /// The run's directory, relative to the study's.
  std::string dir;
  RunOutcome outcome = RunOutcome::kNotRun;
  /// Why it failed or stopped (the run's last words); empty when it completed.
  std::string message;
  /// summary.json; null when the run failed.
  nlohmann::json summary;
  double wall_s = 0.0;
};

struct StudyResult {
  std::vector<Scenario> scenarios;
  std::vector<StudyRun> runs;
  /// Empty when the plots were made (or not asked for), else why not.
  std::string plot_problem;
  int failed() const;
};

/// The scenarios `ferro study` runs by default: DIR/paper-*.yaml, then DIR/fast-*.yaml,
/// hard-*.yaml and transport-*.yaml, each group sorted. Throws InputError when DIR
/// is missing or holds none.
std::vector<std::string> studyScenarioFiles(const std::string& dir);

/// Runs the study and writes its files. Throws InputError (bad options) or
/// ConfigError (a bad scenario file) before running anything, std::runtime_error when the
/// output cannot be written.
StudyResult runStudy(const StudyOptions& options);

/// DIR/results.csv: a header and one row per run (design: docs/benchmarks.md).
void writeResultsCsv(const std::string& path, const StudyResult& result, const StudyOptions& options);

}  // namespace ferro::app
