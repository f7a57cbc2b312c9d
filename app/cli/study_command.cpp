// ferro study [SCENARIO...]: NMPC vs PID over scenarios and seeds (design §8, §9).

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/controllers.hpp"
#include "ferro/app/study.hpp"
#include "ferro/app/sweep.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::cli {
namespace {

struct StudyArgs {
  std::vector<std::string> scenarios;
  bool no_camera = false;
  bool no_plots = false;
  std::string sweep;
  std::string collect;
  std::string executor = "local";
  app::StudyOptions options;
  /// Options a sweep file gives itself, refused beside --sweep.
  std::vector<const CLI::Option*> sweep_gives;
};

/// Puts the sweep file's scenarios, controllers, seeds, settings and keys into the options.
void applySweep(StudyArgs& args) {
  for (const CLI::Option* option : args.sweep_gives) {
    if (option->count() > 0) {
      throw InputError("study: " + option->get_name() + " and --sweep: the sweep file says it (" + args.sweep + ")");
    }
  }
  const app::SweepSpec spec = app::loadSweep(args.sweep);
  app::StudyOptions& options = args.options;
  options.scenario_files = spec.scenario_files;
  options.controllers = spec.controllers;
  options.seeds = spec.seeds;
  options.settings_variants = spec.settings_files;
  options.vary = spec.vary;
  options.sweep_file = spec.file;
  options.resume = true;
}

int collectStudy(StudyArgs& args, const std::string& command_line) {
  app::StudyOptions& options = args.options;
  if (args.no_plots) options.plot_script.clear();
  const app::StudyResult result = app::collectStudy(args.collect, options);
  const int missing = result.missing();
  const int failed = result.failed() - missing;
  fmt::print("collected {} of {} runs into {}/report.md and {}/results.csv ({})\n", result.runs.size() - missing,
             result.runs.size(), args.collect, args.collect, command_line);
  if (!result.plot_problem.empty()) fmt::print(stderr, "ferro study: {}\n", result.plot_problem);
  if (missing > 0 || failed > 0) {
    fmt::print(stderr, "ferro study: {} runs missing (not finished), {} failed (see report.md)\n", missing, failed);
  }
  return missing > 0 || failed > 0 || !result.plot_problem.empty() ? kExitRuntimeFault : kExitOk;
}

int runStudy(StudyArgs& args, const std::string& command_line) {
  app::StudyOptions& options = args.options;
  options.command_line = command_line;
  options.progress = &std::cout;
  if (!args.collect.empty()) return collectStudy(args, command_line);
  if (!args.sweep.empty()) {
    applySweep(args);
  } else {
    options.scenario_files = args.scenarios.empty() ? app::studyScenarioFiles("scenarios") : args.scenarios;
  }
  options.executor = args.executor == "slurm" ? app::StudyExecutor::kSlurm : app::StudyExecutor::kLocal;
  if (options.dry_run && options.executor != app::StudyExecutor::kSlurm) {
    throw InputError("study: --dry-run writes a Slurm job without submitting it; it needs --executor slurm");
  }
  options.camera = !args.no_camera;
  if (args.no_plots) options.plot_script.clear();
  options.ferro_binary = std::filesystem::read_symlink("/proc/self/exe").string();
  const hardware::StopSignal stop;
  options.stop = &stop;
  const app::StudyResult result = app::runStudy(options);
  if (options.executor == app::StudyExecutor::kSlurm) {
    std::size_t pending = 0;
    for (const app::StudyRun& run : result.runs) pending += run.reused ? 0 : 1;
    if (pending == 0) {
      fmt::print("every one of the {} runs finished earlier; ferro study --collect {}\n", result.runs.size(),
                 options.out_dir);
    } else if (result.slurm_job.empty()) {
      fmt::print(
          "wrote {0}/slurm/study.sbatch ({1} array tasks, {2} runs kept) without submitting it: sbatch "
          "{0}/slurm/study.sbatch, then, when they have finished, ferro study --collect {0}\n",
          options.out_dir, pending, result.runs.size() - pending);
    } else {
      fmt::print(
          "submitted Slurm job {1}: {2} array tasks ({3} runs kept); when they have finished, ferro study "
          "--collect {0}\n",
          options.out_dir, result.slurm_job, pending, result.runs.size() - pending);
    }
    return kExitOk;
  }
  const bool plotted = !options.plot_script.empty() && result.plot_problem.empty();
  fmt::print("wrote {0}/report.md and {0}/results.csv{1}\n", options.out_dir,
             plotted ? ", plots in " + options.out_dir + "/plots/" : "");
  if (!result.plot_problem.empty()) fmt::print(stderr, "ferro study: {}\n", result.plot_problem);
  if (stop.requested()) fmt::print(stderr, "ferro study: interrupted by {}\n", stop.signalName());
  if (result.failed() > 0) {
    fmt::print(stderr, "ferro study: {} of {} runs failed or did not run (see report.md)\n", result.failed(),
               result.runs.size());
  }
  return stop.requested() || result.failed() > 0 || !result.plot_problem.empty() ? kExitRuntimeFault : kExitOk;
}

}  // namespace

Command addStudyCommand(CLI::App& app, const std::string& command_line) {
  auto args = std::make_shared<StudyArgs>();
  app::StudyOptions& options = args->options;
  options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.plot_script = FERRO_PLOT_SCRIPT;
  CLI::App* study = app.add_subcommand(
      "study", "NMPC vs PID over scenarios and seeds, in parallel: DIR/report.md, DIR/results.csv, DIR/plots/*.png");
  args->sweep_gives.push_back(study->add_option(
      "scenarios", args->scenarios, "Scenario files (default scenarios/{paper,fast,hard,transport}-*.yaml)"));
  // One argument, split at commas: a scenario file after it stays a scenario.
  args->sweep_gives.push_back(study->add_option("--controllers", options.controllers, "Comma-separated controllers")
                                  ->check(CLI::IsMember(app::controllerNames()))
                                  ->delimiter(',')
                                  ->allow_extra_args(false)
                                  ->default_str("nmpc,pid"));
  args->sweep_gives.push_back(
      study->add_option("--seeds", options.seeds, "Seeds per scenario and controller (plant.seed and the next ones)")
          ->capture_default_str());
  CLI::Option* sweep = study->add_option(
      "--sweep", args->sweep,
      "A sweep file: scenarios x controllers x settings x seeds x varied scenario keys (docs/benchmarks.md); "
      "re-running it keeps the runs already finished");
  CLI::Option* collect =
      study->add_option("--collect", args->collect,
                        "Build DIR's report from the runs that finished (after --executor slurm), listing the rest");
  collect->excludes(sweep);
  study->add_option("--executor", args->executor, "Where the runs run: local, or one Slurm array job (docs/slurm.md)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  study->add_flag("--dry-run", options.dry_run, "With --executor slurm: write DIR/slurm/ without submitting it");
  study->add_option("--sbatch", options.sbatch, "The program that submits the Slurm job")->capture_default_str();
  study->add_option("--out", options.out_dir, "Output directory")->capture_default_str();
  study->add_option("--jobs", options.jobs, "Runs at a time (default: the number of cores)")->capture_default_str();
  study->add_option("--settings", options.settings_file, "Controller settings file passed to every run");
  study->add_flag("--no-camera", args->no_camera, "Every run without the images (ferro sim --no-camera)");
  study->add_option("--plot-script", options.plot_script, "The matplotlib script that draws DIR/plots")
      ->capture_default_str();
  study->add_option("--python", options.python, "The Python (with matplotlib) that runs the plot script")
      ->capture_default_str();
  study->add_flag("--no-plots", args->no_plots, "Skip the plots");
  addBudgetOption(study, options.budget);
  options.profile = app::PlantProfile::kPaper;
  addProfileOption(study, options.profile,
                   "The plant profile of every run (docs/plant.md), replacing the scenarios' plant.profile "
                   "(default: paper)");
  return {study, [args, &command_line] { return runStudy(*args, command_line); }};
}

}  // namespace ferro::cli
