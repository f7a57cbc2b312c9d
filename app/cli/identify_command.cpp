// ferro identify LOG.csv: the droplet's drag and force coefficient from a run's log
// (docs/calibration.md, "Identifying the droplet").

#include <cstdint>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/identify.hpp"

namespace ferro::cli {

Command addIdentifyCommand(CLI::App& app) {
  auto options = std::make_shared<app::IdentifyOptions>();
  CLI::App* command = app.add_subcommand(
      "identify",
      "Fit the droplet's drag k_d and force coefficient k to the motion in a run's log.csv (ferro sim or ferro rig, "
      "best a log of coil steps with the droplet in view); report the fit, its uncertainty and residual, and write "
      "them into a rig file");
  command->add_option("log", options->log, "The run's log.csv (t_s, droplet_x_mm, droplet_y_mm, i1_a .. i5_a)")
      ->required();
  command->add_option("--rig", options->rig, "The rig the log was made on (field map, droplet mass; the output's base)")
      ->capture_default_str();
  command->add_option("--out", options->out,
                      "Write the rig file with the identified k_d and k (as droplet.susceptibility)");
  command->add_option("--report", options->report, "Write the fit as JSON");
  command->add_option("--from-s", options->from_s, "Fit only the log's rows from this time on")
      ->check(finiteRange(0.0, 1e6))
      ->capture_default_str();
  addScaledOption(command, "--coil-lag-ms", options->fit.coil_time_constant_s, 1e-3,
                  "The coils' current rise time L/R, or the driver's current-loop time constant: the force follows it "
                  "within a cycle (the simulated plant's is 5 ms)")
      ->check(finiteRange(0.0, 1000.0));
  command->add_flag("--per-coil-gains", options->fit.per_coil_gains,
                    "Also fit each coil's strength relative to the field map (reported, not written)");
  command
      ->add_option("--disturbance-window-s", options->fit.disturbance_window_s,
                   "Also hold the unexplained force constant over windows this long (0: none)")
      ->check(finiteRange(0.0, 1e5))
      ->capture_default_str();
  command->add_flag(
      "--no-difference", [options](std::int64_t) { options->fit.difference_equations = false; },
      "Fit the equations themselves, not their differences from cycle to cycle (a log without a wandering "
      "force; the differences keep one out of k and k_d)");
  command
      ->add_option_function<double>(
          "--drag-anisotropy",
          [options](double e) {
            options->fit.fit_drag_anisotropy = false;
            options->fit.drag_anisotropy_exponent = e;
          },
          "Hold the drag's anisotropy exponent e at this value instead of fitting it (drag k_d σ^-e along the "
          "droplet's long axis, k_d σ^e across; 0: isotropic)")
      ->check(finiteRange(-3.0, 3.0));
  command
      ->add_option("--max-time-constant-error", options->max_time_constant_error,
                   "A time constant m/k_d known worse than this (relative) keeps the rig's k_d and writes only k/k_d")
      ->check(finiteRange(0.0, 10.0))
      ->capture_default_str();
  return {command, [options] {
            app::identify(*options, std::cout);
            return kExitOk;
          }};
}

}  // namespace ferro::cli
