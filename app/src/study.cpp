#include "ferro/app/provenance.hpp"
#include "ferro/app/study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <unistd.h>

#include "ferro/app/controllers.hpp"
#include "ferro/app/csv.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/app/metric_text.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/app/sha256.hpp"
#include "ferro/app/study_jobs.hpp"
#include "ferro/app/study_slurm.hpp"
#include "ferro/app/study_report.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The default scenario groups of a study, in the order they are run and reported.
const char* const kStudyGroups[] = {"paper-", "fast-", "hard-", "transport-"};

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

void checkOptions(const StudyOptions& options) {
  if (options.scenario_files.empty()) throw InputError("study: no scenarios to run");
  if (options.controllers.empty()) throw InputError("study: --controllers names none");
  const std::vector<std::string>& known = controllerNames();
  for (const std::string& c : options.controllers) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError("study: --controllers: unknown controller '" + c + "' (expected " + list + ")");
    }
    if (std::count(options.controllers.begin(), options.controllers.end(), c) > 1) {
      throw InputError("study: --controllers names '" + c + "' twice");
    }
  }
  if (options.seeds < 1) throw InputError("study: --seeds must be at least 1");
  const double runs = static_cast<double>(options.scenario_files.size()) *
                      static_cast<double>(options.controllers.size()) * options.seeds;
  if (runs > static_cast<double>(bounds::kMaxStudyRuns)) {
    throw InputError(fmt::format(
        "study: {} scenarios x {} controllers x {} seeds (--seeds) is more than {} runs, the most one study makes",
        options.scenario_files.size(), options.controllers.size(), options.seeds, bounds::kMaxStudyRuns));
  }
  if (options.jobs < 1 || options.jobs > bounds::kMaxStudyJobs) {
    throw InputError(fmt::format("study: --jobs must be 1 to {}", bounds::kMaxStudyJobs));
  }
  if (options.ferro_binary.empty()) throw std::invalid_argument("study: no ferro program to run");
  std::error_code unreadable;  // a name too long or a loop of links: not a file either
  if (!options.settings_file.empty() && !fs::is_regular_file(options.settings_file, unreadable)) {
    throw InputError(options.settings_file + ": no such settings file");
  }
  for (const std::string& file : options.settings_variants) {
    if (!fs::is_regular_file(file, unreadable))
      throw InputError(options.sweep_file + ": settings: " + file + ": no such settings file");
  }
  if (!options.settings_variants.empty() && !options.settings_file.empty()) {
    throw InputError("study: --settings and the sweep's settings: give the files in one place (" + options.sweep_file +
                     ")");
  }
  if (!options.plot_script.empty() && !fs::is_regular_file(options.plot_script, unreadable)) {
    throw InputError(options.plot_script + ": no such plot script");
  }
}

Job simJob(const StudyOptions& options, const StudyCase& c, const StudyRun& run) {
  const fs::path dir = fs::path(options.out_dir) / run.dir;
  Job job;
  job.argv = {options.ferro_binary,     "sim",   c.file,      "--controller", run.controller, "--seed",
              fmt::to_string(run.seed), "--out", dir.string()};
  if (!c.settings_file.empty()) {
    job.argv.push_back("--settings");
    job.argv.push_back(c.settings_file);
  }
  if (!options.camera) job.argv.push_back("--no-camera");
  job.argv.push_back("--budget");
  job.argv.push_back(mpc::toString(options.budget));
  if (options.profile) {
    job.argv.push_back("--profile");
    job.argv.push_back(toString(*options.profile));
  }
  job.output_file = (dir / "output.txt").string();
  return job;
}

/// What a finished `ferro sim` left: exit 0 and a summary (completed); exit 1 and a summary
/// (stopped by an interlock); anything else failed.
void collect(const StudyOptions& options, const JobOutcome& outcome, const std::string& output_file, StudyRun& run) {
  run.wall_s = outcome.wall_s;
  const fs::path summary_file = fs::path(options.out_dir) / run.dir / "summary.json";
  if ((outcome.exit_code == 0 || outcome.exit_code == 1) && fs::is_regular_file(summary_file)) {
    std::ifstream in(summary_file);
    run.summary = json::parse(in, nullptr, false);
    if (!run.summary.is_discarded() && run.summary.is_object()) {
      const bool completed = outcome.exit_code == 0 && run.summary.value("stop", "") == "completed";
      run.outcome = completed ? RunOutcome::kCompleted : RunOutcome::kStopped;
      if (!completed) run.message = run.summary.value("stop", "") + ": " + run.summary.value("stop_message", "");
      return;
    }
  }
  run.summary = nullptr;
  run.outcome = RunOutcome::kFailed;
  const std::string said = lastOutputLine(output_file);
  run.message = fmt::format("{} (exit code {})", said.empty() ? "no output" : said, outcome.exit_code);
}

std::string describeProgress(const StudyResult& result, const StudyRun& run, std::size_t finished, std::size_t total,
                             int failed) {
  std::string line = fmt::format("study [{}/{}] {} {} seed {}: {}", finished, total,
                                 result.scenarios[run.scenario].name, run.controller, run.seed, toString(run.outcome));
  if (run.outcome == RunOutcome::kFailed || run.outcome == RunOutcome::kStopped) {
    line += fmt::format(" ({})", run.message);
  } else {
    const TaskKind task = result.scenarios[run.scenario].task;
    if (task == TaskKind::kManipulate) {
      line += fmt::format(", {} of {} objects in their goals, {} disturbed", metricText(run.summary["objects_done"], 0),
                          metricText(run.summary["objects_total"], 0), metricText(run.summary["disturbed"], 0));
    } else {
      const bool transport = task == TaskKind::kTransport;
      line += fmt::format(", {} error rms {}", transport ? "ball" : "droplet",
                          metricText(run.summary[transport ? "ball_error_mm" : "droplet_error_mm"]["rms"], 3, " mm"));
    }
  }
  line += fmt::format(" in {:.1f} s", run.wall_s);
  if (failed > 0) line += fmt::format("; {} failed so far", failed);
  return line;
}

/// Runs the plot script: DIR/plots/*.png. Returns why it did not work, empty when it did.
std::string plot(const StudyOptions& options) {
  if (options.plot_script.empty()) return "";
  if (options.stop != nullptr && options.stop->requested()) return "no plots: the study was interrupted";
  Job job;
  job.argv = {options.python, options.plot_script, options.out_dir};
  job.output_file = (fs::path(options.out_dir) / "plots.log").string();
  job.argv[0] = programOnPath(job.argv[0]);  // execv needs a path
  const JobOutcome outcome = runJobs({job}, 1, nullptr, options.stop).front();
  if (outcome.exit_code == 0) return "";
  if (options.stop != nullptr && options.stop->requested()) {
    return std::string("the plots were interrupted by ") + options.stop->signalName() + "; see " + job.output_file;
  }
  const std::string said = lastOutputLine(job.output_file);
  return options.python + " " + options.plot_script + " failed (exit code " + fmt::to_string(outcome.exit_code) +
         "): " + (said.empty() ? "no output" : said) + "; see " + job.output_file;
}

std::vector<std::string> plotFiles(const std::string& out_dir) {
  std::vector<std::string> files;
  const fs::path dir = fs::path(out_dir) / "plots";
  if (!fs::is_directory(dir)) return files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png") files.push_back((fs::path("plots") / e.path().filename()).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string csvField(const json& value) {
  if (value.is_null()) return "";
  if (value.is_boolean()) return value.get<bool>() ? "1" : "0";
  if (value.is_number_integer()) return fmt::to_string(value.get<long long>());
  if (value.is_number()) return fmt::format("{:.6g}", value.get<double>());
  return csvQuoted(value.is_string() ? value.get<std::string>() : value.dump());
}

/// A summary value by JSON pointer, null when the run has none.
json at(const json& summary, const char* pointer) {
  if (!summary.is_object()) return nullptr;
  const json::json_pointer p(pointer);
  return summary.contains(p) ? summary[p] : json(nullptr);
}

}  // namespace

const char* toString(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kCompleted:
      return "completed";
    case RunOutcome::kStopped:
      return "stopped";
    case RunOutcome::kFailed:
      return "failed";
    case RunOutcome::kNotRun:
      return "not_run";
  }
  return "unknown";
}

const char* toString(StudyExecutor executor) { return executor == StudyExecutor::kSlurm ? "slurm" : "local"; }

int StudyResult::missing() const {
  return static_cast<int>(
      std::count_if(runs.begin(), runs.end(), [](const StudyRun& r) { return r.outcome == RunOutcome::kNotRun; }));
}

int StudyResult::failed() const {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(), [](const StudyRun& r) {
    return r.outcome == RunOutcome::kFailed || r.outcome == RunOutcome::kNotRun;
  }));
}

std::vector<std::string> studyScenarioFiles(const std::string& dir) {
  return scenarioFiles(dir, {std::begin(kStudyGroups), std::end(kStudyGroups)},
                       "run from the repository root or name scenario files");
}

namespace {

/// "ferro sim ...": the command line a run's provenance records for its argv.
std::string commandText(const std::vector<std::string>& argv) {
  std::string line = "ferro";
  for (std::size_t i = 1; i < argv.size(); ++i) line += " " + argv[i];
  return line;
}

/// A case's label in the report: the scenario's name and what the case sets.
std::string caseLabel(const StudyOptions& options, const StudyCase& c) {
  std::string what;
  for (std::size_t k = 0; k < c.values.size(); ++k) {
    what += fmt::format("{}{}={}", what.empty() ? "" : ", ", options.vary[k].key, c.values[k]);
  }
  if (!options.settings_variants.empty()) {
    what += fmt::format("{}settings={}", what.empty() ? "" : ", ", fs::path(c.settings_file).stem().string());
  }
  return what.empty() ? c.name : c.name + " [" + what + "]";
}

/// The file whose text a case's runs read, with the sweep's values in it; throws InputError
/// naming the sweep, the values and the scenario when the copy is no valid scenario.
std::string writeCaseScenario(const StudyOptions& options, const StudyCase& c, const std::string& base_text,
                              long combination_index) {
  std::string text = base_text;
  std::string values;
  const std::vector<std::size_t> at = combination(options.vary, combination_index);
  for (std::size_t k = 0; k < options.vary.size(); ++k) {
    values += fmt::format("{}{} = {}", values.empty() ? "" : ", ", options.vary[k].key, c.values[k]);
    try {
      text = withValue(text, options.vary[k].key, options.vary[k].values[at[k]]);
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("{}: vary: {} in {}: {}", options.sweep_file, options.vary[k].key,
                                   options.scenario_files[c.source], e.what()));
    }
  }
  const fs::path folder = pathInside(options.out_dir, fs::path("scenarios") / c.name);
  fs::create_directories(folder);
  const fs::path file = folder / fmt::format("v{:03d}.yaml", combination_index);
  const std::string header = fmt::format("# {} with {} (ferro study --sweep {})\n", options.scenario_files[c.source],
                                         values, options.sweep_file);
  std::ofstream out(file);
  out << header << text;
  if (!out) throw std::runtime_error(file.string() + ": cannot write the sweep's scenario");
  return file.string();
}

/// The exit code a finished run left in its folder; none while it has not finished.
std::optional<int> exitCodeIn(const fs::path& dir) {
  std::ifstream in(dir / "exit_code");
  int code = -1;
  if (!(in >> code)) return std::nullopt;
  return code;
}

/// Whether a run's folder holds the finished result of this very run: its exit code, and a
/// summary of the same command, scenario text and program.
bool finishedEarlier(const StudyOptions& options, const StudyRun& run, const std::string& scenario_sha) {
  const fs::path dir = fs::path(options.out_dir) / run.dir;
  const std::optional<int> code = exitCodeIn(dir);
  if (!code || (*code != 0 && *code != 1)) return false;
  std::ifstream in(dir / "summary.json");
  if (!in) return false;
  const json summary = json::parse(in, nullptr, false);
  if (summary.is_discarded() || !summary.is_object()) return false;
  // A run a signal stopped (the study interrupted, a Slurm task cancelled) did not finish.
  if (summary.value("stop", "") == "signal") return false;
  const json provenance = summary.value("provenance", json::object());
  return provenance.value("command", "") == commandText(run.argv) &&
         provenance.value("scenario_sha256", "") == scenario_sha &&
         provenance.value("ferro_version", "") == ferroVersion();
}

/// Reads a finished run's exit code (written beside its output) and summary into `run`; a run
/// with neither has not finished (missing).
void collectFromDisk(const StudyOptions& options, StudyRun& run) {
  const fs::path dir = fs::path(options.out_dir) / run.dir;
  const std::optional<int> code = exitCodeIn(dir);
  JobOutcome outcome;
  if (!code) {
    run.outcome = RunOutcome::kNotRun;
    run.message = fs::exists(dir / "output.txt") ? "started, never finished (no exit_code)" : "never ran";
    return;
  }
  outcome.exit_code = *code;
  std::ifstream wall_in(dir / "wall_s");
  wall_in >> outcome.wall_s;
  collect(options, outcome, (dir / "output.txt").string(), run);
}

void writeExitCode(const StudyOptions& options, const StudyRun& run, const JobOutcome& outcome) {
  const fs::path dir = fs::path(options.out_dir) / run.dir;
  std::ofstream(dir / "wall_s") << fmt::format("{:.3f}\n", outcome.wall_s);
  std::ofstream(dir / "exit_code") << outcome.exit_code << "\n";
}

json caseJson(const StudyCase& c) {
  return {{"source", c.source}, {"name", c.name}, {"values", c.values}, {"settings_file", c.settings_file},
          {"file", c.file},     {"dir", c.dir}};
}

/// DIR/study.json: what `ferro study --collect DIR` needs to read the runs back.
void writeStudyJson(const StudyOptions& options, const StudyResult& result) {
  json vary = json::array();
  for (const SweepKey& k : options.vary) {
    json values = json::array();
    for (const YAML::Node& v : k.values) values.push_back(valueText(v));
    vary.push_back({{"key", k.key}, {"values", values}});
  }
  json cases = json::array();
  for (const StudyCase& c : result.cases) cases.push_back(caseJson(c));
  json runs = json::array();
  for (const StudyRun& r : result.runs) {
    runs.push_back(
        {{"case", r.scenario}, {"controller", r.controller}, {"seed", r.seed}, {"dir", r.dir}, {"argv", r.argv}});
  }
  const json doc = {{"ferro_version", ferroVersion()},
                    {"command_line", options.command_line},
                    {"sweep_file", options.sweep_file},
                    {"scenario_files", options.scenario_files},
                    {"controllers", options.controllers},
                    {"seeds", options.seeds},
                    {"settings_file", options.settings_file},
                    {"settings_variants", options.settings_variants},
                    {"camera", options.camera},
                    {"budget", mpc::toString(options.budget)},
                    {"profile", options.profile ? json(toString(*options.profile)) : json(nullptr)},
                    {"executor", toString(options.executor)},
                    {"jobs", options.jobs},
                    {"slurm_job", result.slurm_job},
                    {"vary", vary},
                    {"cases", cases},
                    {"runs", runs}};
  const fs::path file = fs::path(options.out_dir) / "study.json";
  std::ofstream out(file);
  out << doc.dump(1) << "\n";
  if (!out) throw std::runtime_error(file.string() + ": cannot write the study's plan");
}

/// Reads every scenario, makes the cases (writing a sweep's scenario copies) and the runs, and
/// readies each run's folder: emptied, or kept when it finished earlier and `resume` is set.
StudyResult planStudy(const StudyOptions& options) {
  StudyResult result;
  // Every file is read before anything runs: a typo fails at once, not after minutes.
  std::vector<Scenario> sources;
  std::vector<std::string> texts;
  for (const std::string& file : options.scenario_files) {
    try {
      sources.push_back(loadScenario(file, options.profile));
    } catch (const ConfigError& e) {
      if (options.sweep_file.empty()) throw;
      throw InputError(fmt::format("{}: scenarios: {}", options.sweep_file, e.what()));
    }
    std::ifstream in(file);
    texts.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  for (std::size_t i = 0; i < sources.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (sources[i].name == sources[j].name) {
        throw InputError(options.scenario_files[i] + ": scenario name '" + sources[i].name + "' is also the name of " +
                         options.scenario_files[j]);
      }
    }
  }
  prepareOutputDir(options.out_dir, "--out");

  const long combinations = options.vary.empty() ? 1 : combinationCount(options.vary);
  const std::vector<std::string> settings =
      options.settings_variants.empty() ? std::vector<std::string>{options.settings_file} : options.settings_variants;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    for (long v = 0; v < combinations; ++v) {
      for (std::size_t k = 0; k < settings.size(); ++k) {
        StudyCase c;
        c.source = s;
        c.name = sources[s].name;
        c.settings_file = settings[k];
        const std::vector<std::size_t> at = combination(options.vary, v);
        for (std::size_t key = 0; key < options.vary.size(); ++key) {
          c.values.push_back(valueText(options.vary[key].values[at[key]]));
        }
        std::string tag = options.vary.empty() ? "" : fmt::format("v{:03d}", v);
        if (!options.settings_variants.empty()) tag += fmt::format("{}s{}", tag.empty() ? "" : "-", k);
        c.dir = (fs::path("runs") / c.name / tag).lexically_normal().string();
        if (!c.dir.empty() && c.dir.back() == '/') c.dir.pop_back();
        Scenario scenario;
        if (options.vary.empty()) {
          c.file = options.scenario_files[s];
          scenario = sources[s];
        } else {
          c.file = writeCaseScenario(options, c, texts[s], v);
          try {
            scenario = loadScenario(c.file, options.profile);
          } catch (const ConfigError& e) {
            throw InputError(fmt::format("{}: vary: {} makes {} no valid scenario: {}", options.sweep_file,
                                         caseLabel(options, c), options.scenario_files[s], e.what()));
          }
        }
        scenario.name = caseLabel(options, c);
        result.scenarios.push_back(std::move(scenario));
        result.cases.push_back(std::move(c));
      }
    }
  }

  for (std::size_t i = 0; i < result.scenarios.size(); ++i) {
    const Scenario& scenario = result.scenarios[i];
    const std::string& file = result.cases[i].file;
    if (scenario.plant.seed + static_cast<std::uint64_t>(options.seeds - 1) > bounds::kMaxSeed) {
      throw InputError(fmt::format("{}: plant.seed {} and the {} seeds after it (--seeds) pass {}, the largest seed",
                                   file, scenario.plant.seed, options.seeds - 1, bounds::kMaxSeed));
    }
    // Every seed's plant, before any run: a draw that cannot be built fails them all at once.
    Scenario seeded = scenario;
    for (int k = 0; k < options.seeds; ++k, ++seeded.plant.seed) requireBuildablePlant(seeded);
  }

  for (std::size_t s = 0; s < result.scenarios.size(); ++s) {
    const StudyCase& c = result.cases[s];
    const std::string scenario_sha = fileSha256(c.file);
    for (const std::string& controller : options.controllers) {
      for (int k = 0; k < options.seeds; ++k) {
        StudyRun run;
        run.scenario = s;
        run.controller = controller;
        run.seed = result.scenarios[s].plant.seed + static_cast<std::uint64_t>(k);
        run.dir = (fs::path(c.dir) / fmt::format("{}-seed{}", controller, run.seed)).string();
        run.argv = simJob(options, c, run).argv;
        // A run's directory holds only this run: an old summary must not pass for a new one.
        // The name is checked when read; a link on the way could still lead outside --out.
        fs::create_directories(pathInside(options.out_dir, fs::path(run.dir).parent_path()));
        const fs::path dir = pathInside(options.out_dir, run.dir);
        run.reused = options.resume && finishedEarlier(options, run, scenario_sha);
        if (!run.reused) {
          fs::remove_all(dir);
          fs::create_directories(dir);
        }
        result.runs.push_back(run);
      }
    }
  }
  return result;
}

StudyEnvironment startEnvironment() {
  StudyEnvironment environment;
  environment.cores = std::thread::hardware_concurrency();
  environment.load_start = loadAverage1m();
  environment.date = utcNow();
  return environment;
}

/// results.csv, the plots and report.md of the runs as collected.
void writeStudyFiles(StudyResult& result, const StudyOptions& options, StudyEnvironment environment,
                     std::chrono::steady_clock::time_point started) {
  writeResultsCsv((fs::path(options.out_dir) / "results.csv").string(), result, options);
  // Plots of an earlier run of the study must not pass for this one's.
  fs::remove_all(fs::path(options.out_dir) / "plots");
  result.plot_problem = plot(options);
  environment.plots = plotFiles(options.out_dir);
  environment.load_end = loadAverage1m();
  environment.load_max = std::fmax(environment.load_start, environment.load_end);
  for (const StudyRun& run : result.runs) {
    const nlohmann::json& p =
        run.summary.is_object() ? run.summary.value("provenance", json::object()) : json::object();
    for (const char* key : {"load_average_start", "load_average_end"}) {
      if (p.contains(key) && p[key].is_number())
        environment.load_max = std::fmax(environment.load_max, p[key].get<double>());
    }
  }
  environment.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (options.stop != nullptr && options.stop->requested()) environment.interrupted_by = options.stop->signalName();

  const fs::path report = fs::path(options.out_dir) / "report.md";
  std::ofstream out(report);
  out << studyReport(result, options, environment);
  if (!out) throw std::runtime_error(report.string() + ": cannot write the report");
}

}  // namespace

StudyResult runStudy(const StudyOptions& options) {
  checkOptions(options);
  const auto started = std::chrono::steady_clock::now();
  const StudyEnvironment environment = startEnvironment();
  StudyResult result = planStudy(options);

  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < result.runs.size(); ++i) {
    if (!result.runs[i].reused) pending.push_back(i);
  }
  if (options.executor == StudyExecutor::kSlurm) {
    result.slurm_job = submitToSlurm(options, result, pending);
    writeStudyJson(options, result);
    for (StudyRun& run : result.runs) {
      if (run.reused) collectFromDisk(options, run);
    }
    return result;
  }
  writeStudyJson(options, result);

  std::vector<Job> jobs;
  for (std::size_t i : pending) {
    Job job;
    job.argv = result.runs[i].argv;
    job.output_file = (fs::path(options.out_dir) / result.runs[i].dir / "output.txt").string();
    jobs.push_back(std::move(job));
  }
  std::size_t finished = 0;
  int failed = 0;
  runJobs(
      jobs, options.jobs,
      [&](std::size_t index, const JobOutcome& outcome) {
        StudyRun& run = result.runs[pending[index]];
        writeExitCode(options, run, outcome);
        collect(options, outcome, jobs[index].output_file, run);
        ++finished;
        failed += run.outcome == RunOutcome::kFailed ? 1 : 0;
        if (options.progress != nullptr) {
          *options.progress << describeProgress(result, run, finished, jobs.size(), failed) << std::endl;
        }
      },
      options.stop);
  for (StudyRun& run : result.runs) {
    if (run.reused) collectFromDisk(options, run);
  }
  if (options.progress != nullptr && jobs.size() < result.runs.size()) {
    *options.progress << fmt::format("study: {} of {} runs kept from an earlier run of the same command",
                                     result.runs.size() - jobs.size(), result.runs.size())
                      << std::endl;
  }
  writeStudyFiles(result, options, environment, started);
  return result;
}

StudyResult collectStudy(const std::string& out_dir, const StudyOptions& presentation) {
  const auto started = std::chrono::steady_clock::now();
  const StudyEnvironment environment = startEnvironment();
  const fs::path file = fs::path(out_dir) / "study.json";
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": no such file; expected the folder of a `ferro study --out DIR`");
  const json doc = json::parse(in, nullptr, false);
  StudyOptions options = presentation;
  StudyResult result;
  try {
    if (doc.is_discarded() || !doc.is_object()) throw std::invalid_argument("not a JSON object");
    options.out_dir = out_dir;
    options.sweep_file = doc.at("sweep_file").get<std::string>();
    options.scenario_files = doc.at("scenario_files").get<std::vector<std::string>>();
    options.controllers = doc.at("controllers").get<std::vector<std::string>>();
    options.seeds = doc.at("seeds").get<int>();
    options.settings_file = doc.at("settings_file").get<std::string>();
    options.settings_variants = doc.at("settings_variants").get<std::vector<std::string>>();
    options.camera = doc.at("camera").get<bool>();
    options.budget = doc.at("budget").get<std::string>() == "wall" ? mpc::BudgetMode::kWall : mpc::BudgetMode::kVirtual;
    options.profile = doc.at("profile").is_null()
                          ? std::nullopt
                          : std::optional<PlantProfile>(plantProfileFromName(doc.at("profile").get<std::string>()));
    options.executor = doc.at("executor").get<std::string>() == "slurm" ? StudyExecutor::kSlurm : StudyExecutor::kLocal;
    options.jobs = doc.at("jobs").get<int>();
    // The report quotes the study as it was asked for, and how it was collected.
    const std::string asked = doc.at("command_line").get<std::string>();
    options.command_line =
        presentation.command_line.empty() ? asked : asked + "`, collected by `" + presentation.command_line;
    result.slurm_job = doc.at("slurm_job").get<std::string>();
    for (const json& k : doc.at("vary")) {
      SweepKey key{k.at("key").get<std::string>(), {}};
      for (const json& v : k.at("values")) key.values.push_back(YAML::Load(v.get<std::string>()));
      options.vary.push_back(std::move(key));
    }
    for (const json& c : doc.at("cases")) {
      StudyCase sc;
      sc.source = c.at("source").get<std::size_t>();
      sc.name = c.at("name").get<std::string>();
      sc.values = c.at("values").get<std::vector<std::string>>();
      sc.settings_file = c.at("settings_file").get<std::string>();
      sc.file = c.at("file").get<std::string>();
      sc.dir = c.at("dir").get<std::string>();
      if (sc.source >= options.scenario_files.size() || sc.values.size() != options.vary.size()) {
        throw std::invalid_argument("a case that does not match the study's scenarios and keys");
      }
      result.cases.push_back(std::move(sc));
    }
    for (const json& r : doc.at("runs")) {
      StudyRun run;
      run.scenario = r.at("case").get<std::size_t>();
      run.controller = r.at("controller").get<std::string>();
      run.seed = r.at("seed").get<std::uint64_t>();
      run.dir = r.at("dir").get<std::string>();
      run.argv = r.at("argv").get<std::vector<std::string>>();
      if (run.scenario >= result.cases.size()) throw std::invalid_argument("a run of no case");
      if (result.runs.size() >= static_cast<std::size_t>(bounds::kMaxStudyRuns)) {
        throw std::invalid_argument(fmt::format("more than {} runs, the most one study makes", bounds::kMaxStudyRuns));
      }
      pathInside(out_dir, run.dir);  // a run's folder named by a file is still inside the study's
      result.runs.push_back(std::move(run));
    }
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": not a study's plan as `ferro study` writes it (" + e.what() + ")");
  }
  for (const StudyCase& c : result.cases) {
    Scenario scenario = loadScenario(c.file, options.profile);
    scenario.name = caseLabel(options, c);
    result.scenarios.push_back(std::move(scenario));
  }
  for (StudyRun& run : result.runs) collectFromDisk(options, run);
  writeStudyFiles(result, options, environment, started);
  return result;
}

void writeResultsCsv(const std::string& path, const StudyResult& result, const StudyOptions& options) {
  // Columns: what identifies the run, how it ended, then summary.json's metrics (flattened,
  // units in the names), then what the plots need.
  static const std::pair<const char*, const char*> kMetrics[] = {
      {"duration_s", "/duration_s"},
      {"cycles", "/cycles"},
      {"droplet_rms_mm", "/droplet_error_mm/rms"},
      {"droplet_p95_mm", "/droplet_error_mm/p95"},
      {"droplet_max_mm", "/droplet_error_mm/max"},
      {"angle_rms_deg", "/angle_error_deg/rms"},
      {"angle_max_deg", "/angle_error_deg/max"},
      {"ball_rms_mm", "/ball_error_mm/rms"},
      {"ball_p95_mm", "/ball_error_mm/p95"},
      {"ball_max_mm", "/ball_error_mm/max"},
      {"ball_progress", "/ball_progress"},
      {"completed", "/completed"},
      {"time_to_complete_s", "/time_to_complete_s"},
      {"ball_speed_mm_s", "/ball_speed_mm_s"},
      {"max_abs_current_a", "/max_abs_current_a"},
      {"mean_power_w", "/mean_power_w"},
      {"max_power_w", "/max_power_w"},
      {"solve_p50_ms", "/solve_ms/p50"},
      {"solve_p99_ms", "/solve_ms/p99"},
      {"solve_max_ms", "/solve_ms/max"},
      {"cycle_p99_ms", "/cycle_ms/p99"},
      {"deadline_misses", "/deadline_misses"},
      {"fallbacks", "/fallbacks"},
      {"tracker_lost_cycles", "/tracker_lost_cycles"},
  };
  std::ofstream out(path);
  std::string header = "scenario,controller,seed,outcome,message";
  for (const auto& [name, pointer] : kMetrics) header += fmt::format(",{}", name);
  // Columns added later come last, so that readers by position keep working.
  header +=
      ",task,current_limit_a,camera,wall_s,run_dir,droplet_axis_max_mm,plant_profile,objects_total,objects_done,"
      "disturbed,tolerance_violation_s";
  // A sweep's columns: the settings file of each run, then one per varied key, named by it.
  if (!options.settings_variants.empty()) header += ",settings";
  for (const SweepKey& key : options.vary) header += "," + csvQuoted(key.key);
  out << header << "\n";
  for (const StudyRun& run : result.runs) {
    const Scenario& scenario = result.scenarios[run.scenario];
    const StudyCase& c = result.cases[run.scenario];
    std::string row = fmt::format("{},{},{},{},{}", csvField(c.name), run.controller, run.seed, toString(run.outcome),
                                  csvField(run.message));
    for (const auto& [name, pointer] : kMetrics) row += "," + csvField(at(run.summary, pointer));
    row += fmt::format(",{},{},{},{},{},{},{},{},{},{},{}\n", taskKindName(scenario),
                       csvField(scenario.rig.coils.max_current_a), options.camera ? 1 : 0, csvField(run.wall_s),
                       csvField(run.dir), csvField(at(run.summary, "/droplet_error_mm/axis_max")),
                       toString(scenario.profile), csvField(at(run.summary, "/objects_total")),
                       csvField(at(run.summary, "/objects_done")), csvField(at(run.summary, "/disturbed")),
                       csvField(at(run.summary, "/tolerance_violation_s")));
    row.pop_back();  // the line's end comes after the sweep's columns
    if (!options.settings_variants.empty()) row += "," + csvField(c.settings_file);
    for (const std::string& value : c.values) row += "," + csvField(value);
    out << row << "\n";
  }
  if (!out) throw std::runtime_error(path + ": cannot write the results");
}

}  // namespace ferro::app
