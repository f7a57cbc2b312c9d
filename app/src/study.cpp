#include "ferro/app/provenance.hpp"
#include "ferro/app/study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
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
#include "ferro/app/study_jobs.hpp"
#include "ferro/app/study_report.hpp"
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

/// The last non-empty line of a run's output: its error message when it failed.
std::string lastLine(const std::string& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last;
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
  if (!options.plot_script.empty() && !fs::is_regular_file(options.plot_script, unreadable)) {
    throw InputError(options.plot_script + ": no such plot script");
  }
}

Job simJob(const StudyOptions& options, const std::string& scenario_file, const StudyRun& run) {
  const fs::path dir = fs::path(options.out_dir) / run.dir;
  Job job;
  job.argv = {options.ferro_binary,     "sim",   scenario_file, "--controller", run.controller, "--seed",
              fmt::to_string(run.seed), "--out", dir.string()};
  if (!options.settings_file.empty()) {
    job.argv.push_back("--settings");
    job.argv.push_back(options.settings_file);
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
  const std::string said = lastLine(output_file);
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
  // execv needs a path: find the interpreter on PATH as a shell would.
  if (job.argv[0].find('/') == std::string::npos) {
    std::stringstream path(std::getenv("PATH") != nullptr ? std::getenv("PATH") : "/usr/bin:/bin");
    std::string entry;
    while (std::getline(path, entry, ':')) {
      const fs::path candidate = fs::path(entry) / job.argv[0];
      if (::access(candidate.c_str(), X_OK) == 0) {
        job.argv[0] = candidate.string();
        break;
      }
    }
  }
  const JobOutcome outcome = runJobs({job}, 1, nullptr, options.stop).front();
  if (outcome.exit_code == 0) return "";
  if (options.stop != nullptr && options.stop->requested()) {
    return std::string("the plots were interrupted by ") + options.stop->signalName() + "; see " + job.output_file;
  }
  const std::string said = lastLine(job.output_file);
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

int StudyResult::failed() const {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(), [](const StudyRun& r) {
    return r.outcome == RunOutcome::kFailed || r.outcome == RunOutcome::kNotRun;
  }));
}

std::vector<std::string> studyScenarioFiles(const std::string& dir) {
  return scenarioFiles(dir, {std::begin(kStudyGroups), std::end(kStudyGroups)},
                       "run from the repository root or name scenario files");
}

StudyResult runStudy(const StudyOptions& options) {
  checkOptions(options);
  StudyResult result;
  // Every file is read before anything runs: a typo fails at once, not after minutes.
  for (const std::string& file : options.scenario_files)
    result.scenarios.push_back(loadScenario(file, options.profile));
  for (std::size_t i = 0; i < result.scenarios.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (result.scenarios[i].name == result.scenarios[j].name) {
        throw InputError(options.scenario_files[i] + ": scenario name '" + result.scenarios[i].name +
                         "' is also the name of " + options.scenario_files[j]);
      }
    }
  }

  for (std::size_t i = 0; i < result.scenarios.size(); ++i) {
    if (result.scenarios[i].plant.seed + static_cast<std::uint64_t>(options.seeds - 1) > bounds::kMaxSeed) {
      throw InputError(fmt::format("{}: plant.seed {} and the {} seeds after it (--seeds) pass {}, the largest seed",
                                   options.scenario_files[i], result.scenarios[i].plant.seed, options.seeds - 1,
                                   bounds::kMaxSeed));
    }
    // Every seed's plant, before any run: a draw that cannot be built fails them all at once.
    Scenario seeded = result.scenarios[i];
    for (int k = 0; k < options.seeds; ++k, ++seeded.plant.seed) requireBuildablePlant(seeded);
  }

  const auto started = std::chrono::steady_clock::now();
  StudyEnvironment environment;
  environment.cores = std::thread::hardware_concurrency();
  environment.load_start = loadAverage1m();
  environment.date = utcNow();

  prepareOutputDir(options.out_dir, "--out");
  std::vector<Job> jobs;
  for (std::size_t s = 0; s < result.scenarios.size(); ++s) {
    for (const std::string& controller : options.controllers) {
      for (int k = 0; k < options.seeds; ++k) {
        StudyRun run;
        run.scenario = s;
        run.controller = controller;
        run.seed = result.scenarios[s].plant.seed + static_cast<std::uint64_t>(k);
        run.dir =
            (fs::path("runs") / result.scenarios[s].name / fmt::format("{}-seed{}", controller, run.seed)).string();
        // A run's directory holds only this run: an old summary must not pass for a new one.
        // The name is checked when read; a link on the way could still lead outside --out.
        fs::create_directories(pathInside(options.out_dir, fs::path(run.dir).parent_path()));
        const fs::path dir = pathInside(options.out_dir, run.dir);
        fs::remove_all(dir);
        fs::create_directories(dir);
        jobs.push_back(simJob(options, options.scenario_files[s], run));
        result.runs.push_back(run);
      }
    }
  }

  std::size_t finished = 0;
  int failed = 0;
  runJobs(
      jobs, options.jobs,
      [&](std::size_t index, const JobOutcome& outcome) {
        StudyRun& run = result.runs[index];
        collect(options, outcome, jobs[index].output_file, run);
        ++finished;
        failed += run.outcome == RunOutcome::kFailed ? 1 : 0;
        if (options.progress != nullptr) {
          *options.progress << describeProgress(result, run, finished, jobs.size(), failed) << std::endl;
        }
      },
      options.stop);

  writeResultsCsv((fs::path(options.out_dir) / "results.csv").string(), result, options);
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
  out << header
      << ",task,current_limit_a,camera,wall_s,run_dir,droplet_axis_max_mm,plant_profile,objects_total,objects_done,"
         "disturbed\n";
  for (const StudyRun& run : result.runs) {
    const Scenario& scenario = result.scenarios[run.scenario];
    std::string row = fmt::format("{},{},{},{},{}", csvField(scenario.name), run.controller, run.seed,
                                  toString(run.outcome), csvField(run.message));
    for (const auto& [name, pointer] : kMetrics) row += "," + csvField(at(run.summary, pointer));
    row += fmt::format(",{},{},{},{},{},{},{},{},{},{}\n", taskKindName(scenario),
                       csvField(scenario.rig.coils.max_current_a), options.camera ? 1 : 0, csvField(run.wall_s),
                       csvField(run.dir), csvField(at(run.summary, "/droplet_error_mm/axis_max")),
                       toString(scenario.profile), csvField(at(run.summary, "/objects_total")),
                       csvField(at(run.summary, "/objects_done")), csvField(at(run.summary, "/disturbed")));
    out << row;
  }
  if (!out) throw std::runtime_error(path + ": cannot write the results");
}

}  // namespace ferro::app
