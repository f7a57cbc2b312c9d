// ferro calibrate MEASUREMENTS.csv --out FIELD.yaml: fit a field map (design §8, docs/calibration.md).

#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/calibrate.hpp"

namespace ferro::cli {

Command addCalibrateCommand(CLI::App& app) {
  auto cal = std::make_shared<app::CalibrateOptions>();
  CLI::App* calibrate =
      app.add_subcommand("calibrate", "Fit a calibrated field map to field measurements; writes FIELD.yaml");
  calibrate->add_option("measurements", cal->measurements, "Measurement CSV: x_mm,y_mm,coil,current_a,bx_mt,by_mt")
      ->required();
  calibrate->add_option("--out", cal->out, "Output field map (FIELD.yaml)")->required();
  calibrate->add_option("--validate", cal->validate, "Held-out measurements (may add the four gradient columns)");
  calibrate->add_option("--report", cal->report, "Write the residuals as JSON (REPORT.json)");
  addScaledOption(calibrate, "--knot-spacing-mm", cal->fit.knot_spacing_m, 1e-3, "Distance between spline knots")
      ->check(positive());
  calibrate->add_option("--smoothness", cal->fit.smoothness, "Weight of the third-derivative penalty")
      ->check(positive())
      ->capture_default_str();
  calibrate->add_option("--curl-weight", cal->fit.curl_weight, "Weight of the curl-free penalty")
      ->check(nonNegative())
      ->capture_default_str();
  addScaledOption(calibrate, "--repeat-tolerance-mt", cal->csv.repeat_tolerance_t, 1e-3,
                  "How far repeated readings of one point may differ")
      ->check(nonNegative());
  return {calibrate, [cal] {
            app::calibrate(*cal, std::cout);
            return kExitOk;
          }};
}

}  // namespace ferro::cli
