// ferro rig SCENARIO.yaml --camera SRC --port DEV: the closed loop on the real rig (design §8, docs/rig.md).

#include <memory>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/confirm_on_terminal.hpp"
#include "cli/exit_codes.hpp"
#include "cli/console_options.hpp"
#include "cli/options.hpp"
#include "ferro/app/controllers.hpp"
#include "ferro/app/rig_run.hpp"
#include "ferro/app/summary_text.hpp"
#include "ferro/hardware/serial_port.hpp"
#include "ferro/hardware/thread_priority.hpp"

namespace ferro::cli {
namespace {

struct RigArgs {
  std::string scenario;
  std::string settings;
  bool yes = false;
  app::RigOptions options;
};

int runRig(RigArgs& args, const std::string& command_line) {
  const app::Scenario scenario = app::loadScenario(args.scenario);
  app::RigOptions& options = args.options;
  if (!args.settings.empty()) options.settings = app::loadControllerSettings(args.settings);
  // On the rig the wall clock is the constraint the budget stands for.
  options.settings.nmpc.budget_mode = mpc::BudgetMode::kWall;
  options.provenance = {command_line, args.settings};
  if (options.out_dir.empty()) options.out_dir = "runs/" + scenario.name + "-rig-" + options.controller;
  if (!args.yes) {
    options.confirm = [](const std::string& what) {
      return confirmOnTerminal("ferro rig", what, "pass --yes to drive them, or --dry-run to send zeros");
    };
  }
  const hardware::StopSignal stop;
  options.stop = &stop;
  const app::RigOutcome outcome = app::runRig(scenario, options);
  fmt::print("{}\n{}\n{}; wrote {}/log.csv and {}/summary.json\n", app::describeSummary(outcome.summary),
             app::describeRigLoop(outcome.summary), outcome.result.message, options.out_dir, options.out_dir);
  if (outcome.exitCode() == kExitOk) return kExitOk;
  fmt::print(stderr, "ferro rig: stopped ({}): {}; coils commanded to zero\n",
             hardware::toString(outcome.result.reason), outcome.result.message);
  return outcome.exitCode();
}

/// A baud rate termios offers; no description, so that --help shows the option as before.
CLI::Validator baudCheck() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        int baud = 0;
        const bool ok = CLI::detail::lexical_cast(text, baud) && hardware::SerialPort::supportsBaud(baud);
        return ok ? std::string()
                  : fmt::format("expected a baud rate termios offers (e.g. 115200, 230400, 460800, 921600), got '{}'",
                                text.substr(0, 40));
      },
      "");
}

}  // namespace

Command addRigCommand(CLI::App& app, const std::string& command_line) {
  auto args = std::make_shared<RigArgs>();
  app::RigOptions& options = args->options;
  CLI::App* rig = app.add_subcommand(
      "rig", "Closed loop on the real rig (camera + serial DSP); writes DIR/log.csv and DIR/summary.json");
  rig->add_option("scenario", args->scenario, "Scenario file (YAML): the reference, the rig, the duration")->required();
  rig->add_option("--camera", options.camera,
                  "Camera: device number (asked for the rig camera's size and fps; N:width=W,height=H,fps=F,exposure=E "
                  "sets them on V4L2), video file or capture pipeline")
      ->required();
  rig->add_option("--port", options.port, "Serial port of the coil driver's DSP (or ferro dsp-emulator's)")->required();
  rig->add_option("--controller", options.controller, "Controller")
      ->check(CLI::IsMember(app::controllerNames()))
      ->capture_default_str();
  rig->add_option("--out", options.out_dir, "Output directory (default runs/<scenario>-rig-<controller>)");
  rig->add_option("--settings", args->settings, "Controller settings file (YAML; see config/controllers.yaml)");
  rig->add_option("--baud", options.driver.baud, "Serial baud rate")->check(baudCheck())->capture_default_str();
  addScaledOption(rig, "--reply-timeout-ms", options.driver.reply_timeout_s, 1e-3,
                  "Longest wait for the DSP's reply to a command")
      ->check(positive());
  addScaledOption(rig, "--watchdog-ms", options.loop.watchdog_s, 1e-3,
                  "Stop when this long passes between two commands (the DSP's watchdog)")
      ->check(positive());
  addScaledOption(rig, "--max-frame-age-ms", options.loop.max_frame_age_s, 1e-3,
                  "A frame older than this when tracked counts as one without the droplet")
      ->check(positive());
  rig->add_flag("--dry-run", options.dry_run,
                "Run camera, tracker, estimator and controller at the rig's cycle and log everything, but send the "
                "coils zero currents (log.csv: i*_a what was sent, cmd_i*_a what the controller commanded)");
  rig->add_flag("--yes", args->yes,
                "Drive the real coils without asking (needed when standard input is not a terminal)");
  rig->add_option("--loop-priority", options.loop_priority,
                  "Run the loop's thread under SCHED_FIFO at this priority (0: normal scheduling); when the system "
                  "refuses, the run goes on at normal priority with a warning")
      ->check(CLI::Range(0, hardware::kMaxRealtimePriority))
      ->capture_default_str();
  addConsoleOptions(rig, options.console);
  return {rig, [args, &command_line] { return runRig(*args, command_line); }};
}

}  // namespace ferro::cli
