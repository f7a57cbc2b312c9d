// ferro check-rig --port DEV --camera SRC | --sim SCENARIO.yaml: the coils' numbering and
// polarity with the droplet in view (docs/bring-up.md).

#include <memory>
#include <optional>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/check_rig.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::cli {
namespace {

struct CheckRigArgs {
  std::string sim;
  std::string rig = "paper";
  std::optional<std::uint64_t> seed;
  app::CheckRigOptions options;
};

int runCheckRig(CheckRigArgs& args) {
  app::CheckRigOptions& options = args.options;
  std::optional<app::Scenario> scenario;
  if (!args.sim.empty()) {
    scenario = app::loadScenario(args.sim);
    if (args.seed) scenario->plant.seed = *args.seed;
  }
  const Rig rig = scenario ? scenario->rig : loadRig(args.rig);
  // The rig is known only now: the one bound of an option that depends on it.
  if (!(options.check.current_a <= rig.coils.max_current_a)) {
    throw InputError(fmt::format("--current-a: expected at most the rig's limit of {:.3f} A (rig {}), got {:g} A",
                                 rig.coils.max_current_a, rig.name, options.check.current_a));
  }
  const std::string plan = app::describeCheck(rig, options.check);
  const hardware::StopSignal stop;
  options.stop = &stop;
  fmt::print("check-rig on {} (rig {}): {}\n",
             scenario ? "the simulated rig of " + args.sim : options.port + " and " + options.camera, rig.name, plan);
  std::fflush(stdout);
  const app::CheckRigOutcome outcome =
      scenario ? app::checkSimulatedRig(*scenario, options) : app::checkRealRig(rig, options);
  fmt::print("{}; coils commanded to zero\n{}", outcome.result.message, outcome.report.describe(rig));
  std::fflush(stdout);
  if (outcome.result.reason != hardware::StopReason::kCompleted) {
    fmt::print(stderr, "ferro check-rig: stopped ({}): {}\n", hardware::toString(outcome.result.reason),
               outcome.result.message);
  }
  return outcome.exitCode();
}

}  // namespace

Command addCheckRigCommand(CLI::App& app) {
  auto args = std::make_shared<CheckRigArgs>();
  app::CheckRigOptions& options = args->options;
  hardware::CoilCheckSettings& check = options.check;
  CLI::App* command = app.add_subcommand(
      "check-rig",
      "Pulse each coil with the droplet in view: do the channels drive the coils of the rig file, all wired "
      "alike? Exit 0 when they do, 1 with what to fix when not");
  CLI::Option* sim = command->add_option(
      "--sim", args->sim, "Check the simulated rig of this scenario (its plant may swap or reverse coils) instead");
  CLI::Option* port = command->add_option("--port", options.port, "Serial port of the coil driver's DSP");
  CLI::Option* camera =
      command->add_option("--camera", options.camera, "Camera: device number, video file or pipeline");
  CLI::Option* rig = command->add_option("--rig", args->rig, "Rig file or built-in rig name")->capture_default_str();
  CLI::Option* seed =
      addSeedOption(command, "--seed", args->seed, "With --sim: the plant's seed (overrides plant.seed)");
  command->add_option("--current-a", check.current_a, "The pulses' largest current (at most the rig's limit)")
      ->check(positive())
      ->capture_default_str();
  command->add_option("--pulse-s", check.pulse_s, "How long each pulse lasts")
      ->check(finiteRange(0.02, 10.0))
      ->capture_default_str();
  command->add_option("--rest-s", check.rest_s, "Coils off between pulses")
      ->check(finiteRange(0.3, 10.0))
      ->capture_default_str();
  command->add_option("--baud", options.driver.baud, "Serial baud rate")->capture_default_str();
  addScaledOption(command, "--reply-timeout-ms", options.driver.reply_timeout_s, 1e-3,
                  "Longest wait for the DSP's reply to a command")
      ->check(finiteIn(0.0, 999.0, true, "a number of milliseconds in (0, 999]"));
  addScaledOption(command, "--watchdog-ms", options.loop.watchdog_s, 1e-3,
                  "Stop when this long passes between two commands (the DSP's watchdog)")
      ->check(positive());
  addScaledOption(command, "--max-frame-age-ms", options.loop.max_frame_age_s, 1e-3,
                  "A frame older than this when tracked counts as one without the droplet")
      ->check(positive());
  sim->excludes(port)->excludes(camera)->excludes(rig);
  seed->needs(sim);
  command->callback([sim, port, camera] {
    if (sim->count() == 0 && (port->count() == 0 || camera->count() == 0)) {
      throw CLI::ValidationError("check-rig", "give --port and --camera for the real rig, or --sim SCENARIO.yaml");
    }
  });
  return {command, [args] { return runCheckRig(*args); }};
}

}  // namespace ferro::cli
