#pragma once
// `ferro calibrate MEASUREMENTS.csv --out FIELD.yaml [--validate VALIDATION.csv] [--report REPORT.json]`
// (design §8): fits the calibrated field map, writes FIELD.yaml, and reports the residuals on
// the training rows and, with a validation file, on held-out rows (docs/calibration.md).

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "ferro/app/measurement_csv.hpp"
#include "ferro/model/field_fit.hpp"

namespace ferro::app {

struct CalibrateOptions {
  std::string measurements;
  std::string out;
  /// Optional: held-out measurements (may carry the gradient columns) and the JSON report.
  std::string validate;
  std::string report;
  FieldFitSettings fit;
  MeasurementCsvSettings csv;
};

/// Runs the calibration, prints the residual table and what was written to `table`, returns the report
/// (REPORT.json's content; validation keys null without a validation file). Throws ConfigError
/// for bad files and data, before anything is written.
nlohmann::json calibrate(const CalibrateOptions& options, std::ostream& table);

}  // namespace ferro::app
