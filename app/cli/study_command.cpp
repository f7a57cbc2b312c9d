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

namespace ferro::cli {
namespace {

struct StudyArgs {
  std::vector<std::string> scenarios;
  bool no_camera = false;
  bool no_plots = false;
  app::StudyOptions options;
};

int runStudy(StudyArgs& args, const std::string& command_line) {
  app::StudyOptions& options = args.options;
  options.scenario_files = args.scenarios.empty() ? app::studyScenarioFiles("scenarios") : args.scenarios;
  options.camera = !args.no_camera;
  if (args.no_plots) options.plot_script.clear();
  options.ferro_binary = std::filesystem::read_symlink("/proc/self/exe").string();
  options.command_line = command_line;
  options.progress = &std::cout;
  const hardware::StopSignal stop;
  options.stop = &stop;
  const app::StudyResult result = app::runStudy(options);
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
  study->add_option("scenarios", args->scenarios,
                    "Scenario files (default scenarios/{paper,fast,hard,transport}-*.yaml)");
  // One argument, split at commas: a scenario file after it stays a scenario.
  study->add_option("--controllers", options.controllers, "Comma-separated controllers")
      ->check(CLI::IsMember(app::controllerNames()))
      ->delimiter(',')
      ->allow_extra_args(false)
      ->default_str("nmpc,pid");
  study->add_option("--seeds", options.seeds, "Seeds per scenario and controller (plant.seed and the next ones)")
      ->capture_default_str();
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
