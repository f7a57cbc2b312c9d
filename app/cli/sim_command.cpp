// ferro sim SCENARIO.yaml: the closed loop on the simulated rig (design §8).

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/console_options.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/controllers.hpp"
#include "ferro/app/simulation.hpp"
#include "ferro/app/summary_text.hpp"

namespace ferro::cli {
namespace {

struct SimArgs {
  std::string scenario;
  std::string controller = "nmpc";
  std::optional<std::uint64_t> seed;
  std::string out;
  std::string settings;
  bool no_camera = false;
  std::string video;
  std::string overlay;
  mpc::BudgetMode budget = mpc::BudgetMode::kVirtual;
  app::ConsoleOptions console;
  bool realtime = false;
  std::optional<app::PlantProfile> profile;
  std::vector<std::string> snapshots;
  std::vector<std::string> overlay_snapshots;
};

int runSim(const SimArgs& args, const std::string& command_line) {
  app::Scenario scenario = app::loadScenario(args.scenario, args.profile);
  if (args.seed) scenario.plant.seed = *args.seed;
  app::SimulationOptions options;
  options.controller = args.controller;
  if (!args.settings.empty()) options.settings = app::loadControllerSettings(args.settings);
  options.settings.nmpc.budget_mode = args.budget;
  options.provenance = {command_line, args.settings};
  options.out_dir = args.out.empty() ? "runs/" + scenario.name + "-" + args.controller : args.out;
  options.camera = !args.no_camera;
  options.video_path = args.video;
  options.overlay_path = args.overlay;
  options.console = args.console;
  options.realtime = args.realtime;
  for (const std::string& snapshot : args.snapshots) options.snapshots.push_back(app::parseFrameSnapshot(snapshot));
  for (const std::string& snapshot : args.overlay_snapshots)
    options.snapshots.push_back(app::parseFrameSnapshot(snapshot, true));
  const hardware::StopSignal stop;
  options.stop = &stop;
  const nlohmann::json summary = app::runSimulation(scenario, options).summary;
  fmt::print("{}\nwrote {}/log.csv and {}/summary.json\n", app::describeSummary(summary), options.out_dir,
             options.out_dir);
  // The operator's STOP at the console is a deliberate end, not a fault.
  if (summary["stop"] == "completed" || summary["stop"] == "operator") return kExitOk;
  fmt::print(stderr, "ferro sim: stopped early ({}): {}; coils commanded to zero\n", summary["stop"].get<std::string>(),
             summary["stop_message"].get<std::string>());
  return kExitRuntimeFault;
}

}  // namespace

Command addSimCommand(CLI::App& app, const std::string& command_line) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* sim =
      app.add_subcommand("sim", "Closed loop on the simulated rig; writes DIR/log.csv and DIR/summary.json");
  sim->add_option("scenario", args->scenario, "Scenario file (YAML)")->required();
  sim->add_option("--controller", args->controller, "Controller")->check(CLI::IsMember(app::controllerNames()));
  addSeedOption(sim, "--seed", args->seed, "Seed of the plant and camera noise (overrides plant.seed)");
  sim->add_option("--out", args->out, "Output directory (default runs/<scenario>-<controller>)");
  sim->add_option("--settings", args->settings, "Controller settings file (YAML; see config/controllers.yaml)");
  sim->add_flag("--no-camera", args->no_camera,
                "Skip the images: observe the plant's state plus the scenario's camera noise (still through the "
                "estimator)");
  sim->add_option("--video", args->video, "Write the raw camera frames losslessly (FFV1, .avi or .mkv)");
  sim->add_option("--overlay", args->overlay,
                  "Write an annotated video: tracked pose, reference, planned path (FFV1, .avi or .mkv)");
  addBudgetOption(sim, args->budget);
  addConsoleOptions(sim, args->console);
  addRealtimeOption(sim, args->realtime);
  addProfileOption(sim, args->profile,
                   "The simulated rig's plant profile (docs/plant.md), replacing the scenario's plant.profile");
  sim->add_option("--snapshot", args->snapshots,
                  "SECONDS:FILE.png: write the camera frame taken at that time as a PNG (repeatable)");
  sim->add_option("--overlay-snapshot", args->overlay_snapshots,
                  "SECONDS:FILE.png: write that frame annotated, as --overlay draws it, as a PNG (repeatable)");
  return {sim, [args, &command_line] { return runSim(*args, command_line); }};
}

}  // namespace ferro::cli
