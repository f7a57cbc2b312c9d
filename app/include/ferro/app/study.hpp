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
#include "ferro/app/sweep.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/mpc/nmpc_settings.hpp"

namespace ferro::app {

/// Where a study's runs run: here, at most `jobs` at a time; or as one Slurm array job whose
/// every task is one run (docs/slurm.md), collected afterwards with `ferro study --collect`.
enum class StudyExecutor { kLocal, kSlurm };
const char* toString(StudyExecutor executor);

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
  /// A sweep (`--sweep`): each combination of the keys' values is put into a copy of every
  /// scenario (DIR/scenarios/<scenario>/vNNN.yaml), each a case of its own.
  std::vector<SweepKey> vary;
  /// Each case run once with each of these settings files (--settings otherwise).
  std::vector<std::string> settings_variants;
  /// The sweep file, quoted in the report; empty for a plain study.
  std::string sweep_file;
  /// Keep the runs whose summary is complete and from the very same command, binary and
  /// scenario text, and run only the rest (a sweep run again). A plain study starts afresh.
  bool resume = false;
  StudyExecutor executor = StudyExecutor::kLocal;
  /// Slurm: write DIR/slurm/ without submitting it.
  bool dry_run = false;
  /// The program that submits to Slurm (a path, or a name looked up on PATH).
  std::string sbatch = "sbatch";
  /// One line per finished run; null for silence.
  std::ostream* progress = nullptr;
  /// Stops the running runs cleanly and starts no more; the report covers what ran.
  const hardware::StopSignal* stop = nullptr;
};

/// How a run ended: ran to its end; stopped early by an interlock (its summary still counts);
/// failed (no summary: it could not run or crashed); not run (the study was stopped first).
enum class RunOutcome { kCompleted, kStopped, kFailed, kNotRun };
const char* toString(RunOutcome outcome);

/// One scenario as its runs read it: a scenario file, or a copy with a sweep's values in it, and
/// the settings file they run with.
struct StudyCase {
  /// Index into StudyOptions::scenario_files.
  std::size_t source = 0;
  /// The scenario's own name (StudyResult::scenarios holds the case's, with its values).
  std::string name;
  /// The value of each varied key (valueText), in the sweep's order.
  std::vector<std::string> values;
  std::string settings_file;
  /// The scenario file its runs read, and its runs' folder relative to the study's.
  std::string file;
  std::string dir;
};

struct StudyRun {
  std::size_t scenario = 0;  // index into StudyResult::scenarios and ::cases
  std::string controller;
  std::uint64_t seed = 0;
  /// The run's directory, relative to the study's.
  std::string dir;
  RunOutcome outcome = RunOutcome::kNotRun;
  /// The run's command (argv[0] the ferro program).
  std::vector<std::string> argv;
  /// Kept from an earlier run of the same command (resume).
  bool reused = false;
  /// Why it failed or stopped (the run's last words); empty when it completed.
  std::string message;
  /// summary.json; null when the run failed.
  nlohmann::json summary;
  double wall_s = 0.0;
};

struct StudyResult {
  /// One per case: the case's scenario as read, its name with the case's values.
  std::vector<Scenario> scenarios;
  std::vector<StudyCase> cases;
  std::vector<StudyRun> runs;
  /// Empty when the plots were made (or not asked for), else why not.
  std::string plot_problem;
  /// Slurm: the array job's id once submitted; empty otherwise.
  std::string slurm_job;
  int failed() const;
  /// Runs that did not run or have not finished (Slurm tasks still queued or lost).
  int missing() const;
};

/// The scenarios `ferro study` runs by default: DIR/paper-*.yaml, then DIR/fast-*.yaml,
/// hard-*.yaml and transport-*.yaml, each group sorted. Throws InputError when DIR
/// is missing or holds none.
std::vector<std::string> studyScenarioFiles(const std::string& dir);

/// Runs the study and writes its files. Throws InputError (bad options) or
/// ConfigError (a bad scenario file) before running anything, std::runtime_error when the
/// output cannot be written.
StudyResult runStudy(const StudyOptions& options);

/// Collects a study whose runs ran elsewhere (`ferro study --collect DIR`, after a Slurm
/// executor): reads DIR/study.json, every run's files as they are now, and writes results.csv,
/// the plots and report.md as a local study would, the runs not finished listed as missing.
/// Throws InputError when DIR holds no study.
StudyResult collectStudy(const std::string& out_dir, const StudyOptions& presentation);

/// DIR/results.csv: a header and one row per run (design: docs/benchmarks.md).
void writeResultsCsv(const std::string& path, const StudyResult& result, const StudyOptions& options);

}  // namespace ferro::app
