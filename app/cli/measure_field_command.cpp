// ferro measure-field: simulated probe measurements of the plant's true field, not a real rig's (docs/calibration.md).

#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/measure_field.hpp"

namespace ferro::cli {

Command addMeasureFieldCommand(CLI::App& app) {
  auto mf = std::make_shared<app::MeasureFieldOptions>();
  CLI::App* measure = app.add_subcommand(
      "measure-field",
      "SIMULATED probe readings of the simulated plant's true field, for trying calibrate without a rig; writes a "
      "measurement CSV. Not a measurement of a real rig: that is a Hall probe on a grid with `ferro coils --set` "
      "(docs/calibration.md, \"Measuring a real rig\")");
  measure->add_option("--out", mf->out, "Output measurement CSV")->required();
  CLI::Option* from_scenario =
      measure->add_option("--scenario", mf->scenario, "Measure this scenario's plant (rig, plant seed)");
  measure->add_option("--rig", mf->rig, "Rig file or built-in rig name (default plant)")
      ->excludes(from_scenario)
      ->capture_default_str();
  addScaledOption(measure, "--grid-mm", mf->grid_m, 1e-3, "Side of the square grid, centred")->check(positive());
  addScaledOption(measure, "--step-mm", mf->step_m, 1e-3, "Grid step")->check(positive());
  addScaledOption(measure, "--reach-mm", mf->reach_m, 1e-3, "Only points this close to the centre")->check(positive());
  measure->add_option("--random-points", mf->random_points, "This many random points within reach instead of the grid")
      ->check(positive());
  measure->add_option("--current-a", mf->current_a, "Current of every reading (default: the rig's limit)");
  addScaledOption(measure, "--noise-mt", mf->noise_t, 1e-3, "Probe noise per component (standard deviation)")
      ->check(nonNegative());
  addScaledOption(measure, "--position-error-mm", mf->position_error_m, 1e-3,
                  "Probe position error per axis (standard deviation)")
      ->check(nonNegative());
  addSeedOption(measure, "--seed", mf->seed, "Seed of the probe's noise, position error and random points")
      ->default_str(fmt::to_string(mf->seed));
  measure->add_flag("--with-gradients", mf->with_gradients, "Add the true gradient columns (for validation files)");
  return {measure, [mf] {
            app::measureField(*mf, std::cout);
            return kExitOk;
          }};
}

}  // namespace ferro::cli
