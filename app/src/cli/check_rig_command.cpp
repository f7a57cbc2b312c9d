#include "check_rig_command.hpp"

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "ferro/app/check_rig.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/model/rig.hpp"
#include "option_checks.hpp"

namespace ferro::app::cli {
namespace {

struct CheckRigArgs {
  std::string sim;
  std::string rig = "paper";
  std::optional<long long> seed;
  double reply_timeout_ms = 0.0;
  double watchdog_ms = 0.0;
  double max_frame_age_ms = 0.0;
  CheckRigOptions options;
};


int run(CheckRigArgs& args) {
  CheckRigOptions& options = args.options;
  options.driver.reply_timeout_s = args.reply_timeout_ms * 1e-3;
  options.loop.watchdog_s = args.watchdog_ms * 1e-3;
  options.loop.max_frame_age_s = args.max_frame_age_ms * 1e-3;
  std::optional<Scenario> scenario;
  if (!args.sim.empty()) {
    scenario = loadScenario(args.sim);
    if (args.seed) scenario->plant.seed = static_cast<std::uint64_t>(*args.seed);
  }
  const Rig rig = scenario ? scenario->rig : loadRig(args.rig);
  const std::string plan = describeCheck(rig, options.check);
  const hardware::StopSignal stop;
  options.stop = &stop;
  std::cout << "check-rig on " << (scenario ? "the simulated rig of " + args.sim : options.port + " and " + options.camera)
            << " (rig " << rig.name << "): " << plan << std::endl;
  const CheckRigOutcome outcome = scenario ? checkSimulatedRig(*scenario, options) : checkRealRig(rig, options);
  std::cout << outcome.result.message << "; coils commanded to zero\n" << outcome.report.describe(rig) << std::flush;
  if (outcome.result.reason != hardware::StopReason::kCompleted) {
    std::cerr << "ferro check-rig: stopped (" << hardware::toString(outcome.result.reason)
              << "): " << outcome.result.message << "\n";
  }
  return outcome.exitCode();
}

}  // namespace

SubCommand addCheckRigCommand(CLI::App& app) {
  auto args = std::make_shared<CheckRigArgs>();
  args->reply_timeout_ms = args->options.driver.reply_timeout_s * 1e3;
  args->watchdog_ms = args->options.loop.watchdog_s * 1e3;
  args->max_frame_age_ms = args->options.loop.max_frame_age_s * 1e3;
  hardware::CoilCheckSettings& check = args->options.check;
  CLI::App* command = app.add_subcommand(
      "check-rig", "Pulse each coil with the droplet in view: do the channels drive the coils of the rig file, all wired "
                   "alike? Exit 0 when they do, 1 with what to fix when not");
  CLI::Option* sim = command->add_option(
      "--sim", args->sim, "Check the simulated rig of this scenario (its plant may swap or reverse coils) instead");
  CLI::Option* port = command->add_option("--port", args->options.port, "Serial port of the coil driver's DSP");
  CLI::Option* camera = command->add_option("--camera", args->options.camera, "Camera: device number, video file or pipeline");
  CLI::Option* rig = command->add_option("--rig", args->rig, "Rig file or built-in rig name")->capture_default_str();
  CLI::Option* seed = command->add_option("--seed", args->seed, "With --sim: the plant's seed (overrides plant.seed)")
                          ->check(CLI::Range(0LL, static_cast<long long>(bounds::kMaxSeed)));
  command->add_option("--current-a", check.current_a, "The pulses' current (at most the rig's limit)")
      ->check(finiteWithin(1e-3, 1e3, "a current in A"))
      ->capture_default_str();
  command->add_option("--pulse-s", check.pulse_s, "How long each pulse lasts")
      ->check(finiteWithin(0.02, 10.0, "a number of seconds in [0.02, 10]"))
      ->capture_default_str();
  command->add_option("--rest-s", check.rest_s, "Coils off between pulses")
      ->check(finiteWithin(0.3, 10.0, "a number of seconds in [0.3, 10]"))
      ->capture_default_str();
  command->add_option("--baud", args->options.driver.baud, "Serial baud rate")->capture_default_str();
  command->add_option("--reply-timeout-ms", args->reply_timeout_ms, "Longest wait for the DSP's reply to a command")
      ->check(finiteWithin(1e-3, 999.0, "a number of milliseconds in (0, 1000)"))
      ->capture_default_str();
  command->add_option("--watchdog-ms", args->watchdog_ms, "Stop when this long passes between two commands")
      ->check(finiteWithin(1.0, 1e5, "a number of milliseconds in [1, 100000]"))
      ->capture_default_str();
  command->add_option("--max-frame-age-ms", args->max_frame_age_ms,
                      "A frame older than this when tracked counts as one without the droplet")
      ->check(finiteWithin(1.0, 1e5, "a number of milliseconds in [1, 100000]"))
      ->capture_default_str();
  sim->excludes(port)->excludes(camera)->excludes(rig);
  seed->needs(sim);
  command->callback([sim, port, camera] {
    if (sim->count() == 0 && (port->count() == 0 || camera->count() == 0)) {
      throw CLI::ValidationError("check-rig", "give --port and --camera for the real rig, or --sim SCENARIO.yaml");
    }
  });
  return SubCommand{command, [args] { return run(*args); }};
}

}  // namespace ferro::app::cli
