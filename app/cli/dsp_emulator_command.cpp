// ferro dsp-emulator: the coil driver's DSP on a pseudo-terminal (design §8, docs/protocol.md).

#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "ferro/app/dsp_emulator_command.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::cli {
namespace {

struct DspArgs {
  /// The rig whose current limit the emulator enforces.
  std::string rig = "paper";
  app::DspEmulatorOptions options;
};

}  // namespace

Command addDspEmulatorCommand(CLI::App& app) {
  auto args = std::make_shared<DspArgs>();
  sim::DspEmulatorSettings& settings = args->options.settings;
  sim::FaultInjection& faults = settings.faults;
  // Given --delay-ms alone, every reply is held back.
  faults.delay_probability = 1.0;
  CLI::App* emulator = app.add_subcommand(
      "dsp-emulator", "Coil-driver DSP emulator on a pseudo-terminal; prints its path first, serves until stopped");
  emulator->add_option("--rig", args->rig, "Rig file or built-in rig name (the current limit)")->capture_default_str();
  // The firmware counts its watchdog in a 32-bit microsecond clock: a minute at most.
  addScaledOption(emulator, "--watchdog-ms", settings.watchdog_s, 1e-3,
                  "Zero the coils when no valid command comes for this long")
      ->check(finiteIn(0.0, 60000.0, true, "a number of milliseconds in (0, 60000]"));
  emulator
      ->add_option("--faults-after", faults.after_commands,
                   "Answer this many commands faithfully before injecting drops, corruption and delays")
      ->check(nonNegative())
      ->capture_default_str();
  emulator->add_option("--drop", faults.drop_probability, "Probability of not sending a reply")
      ->check(finiteRange(0.0, 1.0))
      ->capture_default_str();
  emulator->add_option("--corrupt", faults.corrupt_probability, "Probability of changing one byte of a reply")
      ->check(finiteRange(0.0, 1.0))
      ->capture_default_str();
  addScaledOption(emulator, "--delay-ms", faults.delay_s, 1e-3, "Hold replies back by this long")
      ->check(finiteRange(0.0, 10000.0));
  emulator->add_option("--delay-fraction", faults.delay_probability, "Fraction of the replies held back by --delay-ms")
      ->check(finiteRange(0.0, 1.0))
      ->capture_default_str();
  emulator
      ->add_option("--stop-after", faults.stop_after_commands,
                   "Hang after answering this many commands: no more answers, the watchdog zeroes the coils")
      ->check(nonNegative());
  emulator
      ->add_option("--overcurrent-after", faults.overcurrent_after_commands,
                   "Trip an over-current after this many commands")
      ->check(nonNegative());
  // Coils are numbered from 1 on the command line, as in the files and the paper.
  emulator
      ->add_option_function<int>(
          "--dead-coil", [&faults](int coil) { faults.dead_coil = coil - 1; },
          "This coil (1-5) has an open winding: it carries and measures no current, with no fault bit")
      ->check(CLI::Range(1, kNumCoils));
  addSeedOption(emulator, "--seed", faults.seed, "Seed of the injected faults")
      ->default_str(fmt::to_string(faults.seed));
  emulator->add_option("--log", args->options.command_log, "Write every command applied to this CSV file");
  return {emulator, [args] {
            args->options.settings.max_current_a = loadRig(args->rig).coils.max_current_a;
            return app::serveDspEmulator(args->options, stdout);
          }};
}

}  // namespace ferro::cli
