#include "coils_command.hpp"

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "ferro/app/coils_run.hpp"
#include "ferro/app/current_sequence_csv.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/rig.hpp"
#include "option_checks.hpp"

namespace ferro::app::cli {
namespace {

/// How long --set holds its currents and a --pulse lasts unless --hold-s says [s].
constexpr double kDefaultHoldS = 1.0;
constexpr double kDefaultPulseS = 0.2;
/// A pulse's current unless --pulse-a says [A]: well inside the paper rig's 2.5 A.
constexpr double kDefaultPulseA = 1.0;
constexpr int kExitRuntimeFault = 1;

struct CoilsArgs {
  std::string rig = "paper";
  std::string set;
  std::optional<double> hold_s;
  double ramp_s = 0.0;
  std::string sequence;
  int pulse = 0;
  double pulse_a = kDefaultPulseA;
  double reply_timeout_ms = 0.0;
  CoilsOptions options;
};

hardware::CurrentSchedule schedule(const CoilsArgs& args, const Rig& rig) {
  const double limit = rig.coils.max_current_a;
  if (!args.sequence.empty()) return readCurrentSequence(args.sequence, limit);
  if (args.pulse > 0) return hardware::CurrentSchedule::pulse(args.pulse - 1, args.pulse_a, args.hold_s.value_or(kDefaultPulseS), limit);
  return hardware::CurrentSchedule::hold(parseCoilCurrents(args.set), args.hold_s.value_or(kDefaultHoldS), args.ramp_s, limit);
}

int run(CoilsArgs& args) {
  const Rig rig = loadRig(args.rig);
  // Every current against the rig's limit before the port is opened: nothing is sent.
  const hardware::CurrentSchedule plan = schedule(args, rig);
  if (plan.endS() / rig.cycle_s > static_cast<double>(bounds::kMaxRunCycles)) {
    throw std::invalid_argument("the drive would last " + std::to_string(plan.endS()) + " s, more than " +
                                std::to_string(bounds::kMaxRunCycles) + " cycles of " + std::to_string(rig.cycle_s) + " s");
  }
  args.options.driver.reply_timeout_s = args.reply_timeout_ms * 1e-3;
  const hardware::StopSignal stop;
  args.options.stop = &stop;
  const hardware::DriveResult result = runCoils(rig, plan, args.options, std::cout);
  if (result.reason == hardware::StopReason::kCompleted) return 0;
  std::cerr << "ferro coils: stopped (" << hardware::toString(result.reason) << "): " << result.message
            << "; coils commanded to zero\n";
  return kExitRuntimeFault;
}


}  // namespace

SubCommand addCoilsCommand(CLI::App& app) {
  auto args = std::make_shared<CoilsArgs>();
  args->reply_timeout_ms = args->options.driver.reply_timeout_s * 1e3;
  CLI::App* coils = app.add_subcommand(
      "coils", "Drive the coils by hand through the DSP (numbering, polarity, Hall-probe readings); zero at the end");
  coils->add_option("--port", args->options.port, "Serial port of the coil driver's DSP (or ferro dsp-emulator's)")
      ->required();
  coils->add_option("--rig", args->rig, "Rig file or built-in rig name (the current limit, the cycle)")
      ->capture_default_str();
  CLI::Option* set = coils->add_option("--set", args->set, "Currents by 1-based coil in A, e.g. 1=0.5,3=-0.5 (others 0)");
  CLI::Option* sequence = coils->add_option(
      "--sequence", args->sequence,
      "CSV t_s,i1_a,...,i5_a: each row's currents from its t_s to the next row's; the last row (zeros) ends it");
  CLI::Option* pulse =
      coils->add_option("--pulse", args->pulse, "Pulse this coil (1-5) alone, for a polarity check")->check(CLI::Range(1, 5));
  const std::string hold_help = "How long --set holds its currents (default " + messageNumber(kDefaultHoldS) +
                                " s) or a --pulse lasts (default " + messageNumber(kDefaultPulseS) + " s)";
  CLI::Option* hold = coils->add_option("--hold-s", args->hold_s, hold_help)
                          ->check(finiteWithin(1e-3, 1e4, "a number of seconds in [0.001, 10000]"));
  coils->add_option("--ramp-s", args->ramp_s, "With --set: reach the currents, and zero at the end, over this long")
      ->check(finiteWithin(0.0, 1e3, "a number of seconds in [0, 1000]"))
      ->needs(set)
      ->capture_default_str();
  coils->add_option("--pulse-a", args->pulse_a, "The pulse's current in A (its sign too)")
      ->check(finiteWithin(-1e3, 1e3, "a current in A"))
      ->needs(pulse)
      ->capture_default_str();
  coils->add_option("--log", args->options.log,
                    "Write every cycle: t_s, step, i1_a..i5_a sent, meas_i1_a..meas_i5_a measured (CSV)");
  coils->add_option("--baud", args->options.driver.baud, "Serial baud rate")->capture_default_str();
  coils->add_option("--reply-timeout-ms", args->reply_timeout_ms, "Longest wait for the DSP's reply to a command")
      ->check(finiteWithin(1e-3, 999.0, "a number of milliseconds in (0, 1000)"))
      ->capture_default_str();
  set->excludes(sequence)->excludes(pulse);
  sequence->excludes(pulse)->excludes(hold);
  coils->callback([coils, set, sequence, pulse] {
    if (set->count() + sequence->count() + pulse->count() != 1) {
      throw CLI::ValidationError("coils", "give one of --set, --sequence and --pulse");
    }
  });
  return SubCommand{coils, [args] { return run(*args); }};
}

}  // namespace ferro::app::cli
