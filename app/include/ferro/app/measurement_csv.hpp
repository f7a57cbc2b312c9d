#pragma once
// The field-measurement CSV (design §8) read by `ferro calibrate` and written by
// `ferro measure-field`: columns x_mm, y_mm, coil (1-based), current_a, bx_mt, by_mt, in any
// order, optionally followed by all four gradient columns dbx_dx_t_per_m, dbx_dy_t_per_m,
// dby_dx_t_per_m, dby_dy_t_per_m. One row per reading, at any current (the field is linear in
// it). Read strictly: every problem is a ConfigError naming the file, the line and the column.

#include <string>
#include <vector>

#include "ferro/model/field_sample.hpp"

namespace ferro::app {

struct MeasurementCsvSettings {
  /// Rows at the same position for the same coil are repeats and are all fitted; their fields,
  /// scaled to the larger of their currents, may differ by at most this much, else they
  /// conflict [T]. 1 mT is ≈ 20 times a Hall probe's noise and far below a mislabelled row.
  double repeat_tolerance_t = 1e-3;
};

/// Throws ConfigError for an unreadable file, a missing or unknown column, a value that is not
/// a finite number, an unknown coil, a zero current, conflicting repeats or no rows at all.
std::vector<FieldSample> readMeasurements(const std::string& file, const MeasurementCsvSettings& settings = {});
/// The same from CSV text; `label` names it in messages.
std::vector<FieldSample> parseMeasurements(const std::string& text, const std::string& label,
                                           const MeasurementCsvSettings& settings = {});

/// Writes the samples; the gradient columns only when `with_gradients` (then every sample must
/// carry one). Throws ConfigError when the file cannot be written.
void writeMeasurements(const std::string& file, const std::vector<FieldSample>& samples, bool with_gradients);

}  // namespace ferro::app
