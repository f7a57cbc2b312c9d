// ferro coils --port DEV --set|--pulse|--sequence: the coils by hand (docs/bring-up.md).

#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/coils_run.hpp"
#include "ferro/app/current_sequence_csv.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::cli {
namespace {

/// How long --set holds its currents and a --pulse lasts unless --hold-s says [s].
constexpr double kDefaultHoldS = 1.0;
constexpr double kDefaultPulseS = 0.2;
/// A pulse's current unless --pulse-a says [A]: well inside the paper rig's 2.5 A.
constexpr double kDefaultPulseA = 1.0;

struct CoilsArgs {
  std::string rig = "paper";
  std::string set;
  std::optional<double> hold_s;
  double ramp_s = 0.0;
  std::string sequence;
  int pulse = 0;
  double pulse_a = kDefaultPulseA;
  app::CoilsOptions options;
};

hardware::CurrentSchedule schedule(const CoilsArgs& args, const Rig& rig) {
  const double limit = rig.coils.max_current_a;
  if (!args.sequence.empty()) return app::readCurrentSequence(args.sequence, limit);
  // The schedule checks every current against the rig's limit: here that check is of the
  // command line's values, so its refusal is the user's input error.
  try {
    if (args.pulse > 0) {
      return hardware::CurrentSchedule::pulse(args.pulse - 1, args.pulse_a, args.hold_s.value_or(kDefaultPulseS),
                                              limit);
    }
    return hardware::CurrentSchedule::hold(app::parseCoilCurrents(args.set), args.hold_s.value_or(kDefaultHoldS),
                                           args.ramp_s, limit);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: {} (rig {})", args.pulse > 0 ? "--pulse-a" : "--set", e.what(), rig.name));
  }
}

int runCoils(CoilsArgs& args) {
  app::requireOutputsApartFromInputs({{"--log", args.options.log}}, {{"--sequence", args.sequence}});
  const Rig rig = loadRig(args.rig);
  // Every current against the rig's limit before the port is opened: nothing is sent.
  const hardware::CurrentSchedule plan = schedule(args, rig);
  if (plan.endS() / rig.cycle_s > static_cast<double>(app::bounds::kMaxRunCycles)) {
    throw InputError(fmt::format("the drive would last {:g} s, more than {} cycles of {:g} ms", plan.endS(),
                                 app::bounds::kMaxRunCycles, rig.cycle_s * 1e3));
  }
  const hardware::StopSignal stop;
  args.options.stop = &stop;
  const hardware::DriveResult result = app::runCoils(rig, plan, args.options, std::cout);
  if (result.reason == hardware::StopReason::kCompleted) return kExitOk;
  fmt::print(stderr, "ferro coils: stopped ({}): {}; coils commanded to zero\n", hardware::toString(result.reason),
             result.message);
  return kExitRuntimeFault;
}

}  // namespace

Command addCoilsCommand(CLI::App& app) {
  auto args = std::make_shared<CoilsArgs>();
  CLI::App* coils = app.add_subcommand(
      "coils", "Drive the coils by hand through the DSP (numbering, polarity, Hall-probe readings); zero at the end");
  coils->add_option("--port", args->options.port, "Serial port of the coil driver's DSP (or ferro dsp-emulator's)")
      ->required();
  coils->add_option("--rig", args->rig, "Rig file or built-in rig name (the current limit, the cycle)")
      ->capture_default_str();
  CLI::Option* set =
      coils->add_option("--set", args->set, "Currents by 1-based coil in A, e.g. 1=0.5,3=-0.5 (others 0)");
  CLI::Option* sequence = coils->add_option(
      "--sequence", args->sequence,
      "CSV t_s,i1_a,...,i5_a: each row's currents from its t_s to the next row's; the last row (zeros) ends it");
  CLI::Option* pulse = coils->add_option("--pulse", args->pulse, "Pulse this coil (1-5) alone, for a polarity check")
                           ->check(CLI::Range(1, kNumCoils));
  CLI::Option* hold =
      coils
          ->add_option(
              "--hold-s", args->hold_s,
              fmt::format("How long --set holds its currents (default {:g} s) or a --pulse lasts (default {:g} s)",
                          kDefaultHoldS, kDefaultPulseS))
          ->check(finiteIn(1e-3, 1e4, false, "a number of seconds in [0.001, 10000]"));
  coils->add_option("--ramp-s", args->ramp_s, "With --set: reach the currents, and zero at the end, over this long")
      ->check(finiteRange(0.0, 1e3))
      ->needs(set)
      ->capture_default_str();
  coils->add_option("--pulse-a", args->pulse_a, "The pulse's current in A (its sign too)")
      ->check(finiteRange(-1e3, 1e3))
      ->needs(pulse)
      ->capture_default_str();
  coils->add_option("--log", args->options.log,
                    "Write every cycle: t_s, step, i1_a..i5_a sent, meas_i1_a..meas_i5_a measured (CSV)");
  coils->add_option("--baud", args->options.driver.baud, "Serial baud rate")->capture_default_str();
  addScaledOption(coils, "--reply-timeout-ms", args->options.driver.reply_timeout_s, 1e-3,
                  "Longest wait for the DSP's reply to a command")
      ->check(finiteIn(0.0, 999.0, true, "a number of milliseconds in (0, 999]"));
  set->excludes(sequence)->excludes(pulse);
  sequence->excludes(pulse)->excludes(hold);
  coils->callback([set, sequence, pulse] {
    if (set->count() + sequence->count() + pulse->count() != 1) {
      throw CLI::ValidationError("coils", "give one of --set, --sequence and --pulse");
    }
  });
  return {coils, [args] { return runCoils(*args); }};
}

}  // namespace ferro::cli
