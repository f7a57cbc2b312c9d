#pragma once
// `ferro measure-field`: simulated field measurements of the plant's true coils (its per-coil
// calibration error included), as a probe would take them — each coil driven alone at one
// current, a Gaussian reading noise per component and a Gaussian error in where the probe
// really sits — so that calibrate → control can be run end to end (docs/calibration.md).

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "ferro/model/field_map.hpp"
#include "ferro/model/field_sample.hpp"

namespace ferro::app {

struct MeasureFieldOptions {
  /// The plant measured: a scenario file's rig and plant (its seed sets the coils' calibration
  /// error), or, when empty, `rig` with the default plant.
  std::string scenario;
  std::string rig = "paper";
  /// Side of the square grid centred on the workspace centre, and its step [m]: the paper's
  /// 10 cm × 10 cm grid (IV.A, Fig. 5).
  double grid_m = 0.1;
  double step_m = 0.005;
  /// Only points this close to the centre are measured [m]: the grid's corners lie beyond the
  /// iron cores' tips (≈ 51 mm), where no probe fits and the monopole model is singular.
  double reach_m = 0.045;
  /// When set, this many uniformly random positions (in the square, within reach) instead of
  /// the grid: held-out validation points.
  std::optional<int> random_points;
  /// Current of every reading [A]; unset: the rig's current limit, as the paper measured.
  std::optional<double> current_a;
  /// Standard deviation of the probe's reading, per component [T].
  double noise_t = 5e-5;
  /// Standard deviation of the probe's position error, per axis [m].
  double position_error_m = 1e-4;
  /// Seed of the probe's noise, position error and random points.
  std::uint64_t seed = 1;
  /// Also the true gradient at the probe's actual position, scaled by the current.
  bool with_gradients = false;
  std::string out;
};

/// The readings of every coil at every position. Throws InputError for options that
/// describe no measurement (non-positive sizes, a grid that is no whole number of steps,
/// nothing within reach).
std::vector<FieldSample> simulateMeasurements(const FieldMap& truth, double current_a,
                                              const MeasureFieldOptions& options);

/// Loads the plant, simulates, writes options.out and says so on `log`; returns the number of
/// rows. Throws ConfigError for bad files and InputError for bad options, before writing.
std::size_t measureField(const MeasureFieldOptions& options, std::ostream& log);

}  // namespace ferro::app
