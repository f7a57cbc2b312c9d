#include "ferro/app/measure_field.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/input_bounds.hpp"
#include "ferro/app/measurement_csv.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro::app {
namespace {

/// Relative slack for grid arithmetic, so that points exactly at the reach or a grid that is
/// exactly a whole number of steps are not lost to rounding.
constexpr double kRoundingSlack = 1e-9;

std::vector<Vec2> gridPositions(const MeasureFieldOptions& o) {
  const double steps = o.grid_m / o.step_m;
  // Checked as a double first: a tiny step would overflow the count itself.
  if ((steps + 1.0) * (steps + 1.0) > static_cast<double>(bounds::kMaxProbePositions)) {
    throw InputError(
        fmt::format("a {:g} mm grid (--grid-mm) at steps of {:g} mm (--step-mm) has more than {} points, "
                    "the most measured",
                    o.grid_m * 1e3, o.step_m * 1e3, bounds::kMaxProbePositions));
  }
  const long n = std::lround(steps);
  if (n < 1 || std::abs(steps - static_cast<double>(n)) > kRoundingSlack * steps) {
    throw InputError("the grid side (--grid-mm) must be a whole number of steps (--step-mm)");
  }
  std::vector<Vec2> positions;
  // In half steps from the centre, so that the centre line is exactly zero.
  auto coordinate = [&](long i) { return 0.5 * static_cast<double>(2 * i - n) * o.step_m; };
  for (long i = 0; i <= n; ++i) {
    for (long j = 0; j <= n; ++j) {
      const Vec2 p(coordinate(i), coordinate(j));
      if (p.norm() <= o.reach_m * (1.0 + kRoundingSlack)) positions.push_back(p);
    }
  }
  return positions;
}

std::vector<Vec2> randomPositions(const MeasureFieldOptions& o, std::mt19937_64& rng) {
  if (*o.random_points < 1 || *o.random_points > bounds::kMaxProbePositions) {
    throw InputError(
        fmt::format("the number of random points (--random-points) must be 1 to {}", bounds::kMaxProbePositions));
  }
  // Drawn from the square around the smaller of the grid and the reach disc, so that at least
  // π/4 of the draws land: a reach far inside the grid would otherwise hardly ever be hit.
  const double half_side = std::min(o.grid_m / 2.0, o.reach_m);
  std::uniform_real_distribution<double> coordinate(-half_side, half_side);
  std::vector<Vec2> positions;
  while (positions.size() < static_cast<size_t>(*o.random_points)) {
    const Vec2 p = drawVec2([&] { return coordinate(rng); });
    if (p.norm() <= o.reach_m) positions.push_back(p);
  }
  return positions;
}

}  // namespace

std::vector<FieldSample> simulateMeasurements(const FieldMap& truth, double current_a, const MeasureFieldOptions& o) {
  if (!(o.grid_m > 0.0) || !(o.step_m > 0.0) || !(o.reach_m > 0.0)) {
    throw InputError("grid, step and reach (--grid-mm, --step-mm, --reach-mm) must be positive");
  }
  if (!(o.noise_t >= 0.0) || !(o.position_error_m >= 0.0)) {
    throw InputError("noise and position error (--noise-mt, --position-error-mm) must be non-negative");
  }
  if (!std::isfinite(current_a) || current_a == 0.0) {
    throw InputError("the current (--current-a) must be finite and non-zero");
  }
  std::mt19937_64 rng(o.seed);
  const std::vector<Vec2> positions = o.random_points ? randomPositions(o, rng) : gridPositions(o);
  if (positions.empty()) throw InputError("no grid point lies within the reach (--reach-mm)");

  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<FieldSample> samples;
  FieldJet jet;
  for (const Vec2& p : positions) {
    // The probe is placed once per position and reads every coil there.
    const Vec2 actual = p + o.position_error_m * drawVec2([&] { return unit(rng); });
    truth.evaluate(actual, 1, jet);
    for (int c = 0; c < kNumCoils; ++c) {
      FieldSample s;
      s.position = p;
      s.coil = c;
      s.current_a = current_a;
      s.field_t = jet.b.col(c) * current_a + o.noise_t * drawVec2([&] { return unit(rng); });
      if (o.with_gradients) {
        Mat2 g;
        g << jet.d1[0].col(c), jet.d1[1].col(c);
        s.gradient_t_per_m = g * current_a;
      }
      samples.push_back(s);
    }
  }
  return samples;
}

std::size_t measureField(const MeasureFieldOptions& options, std::ostream& log) {
  Rig rig;
  // What the probe measures: the simulated plant's true field (a scenario's plant.true_rig).
  Rig true_rig;
  PlantSettings plant;
  if (options.scenario.empty()) {
    rig = loadRig(options.rig);
    true_rig = rig;
  } else {
    const Scenario scenario = loadScenario(options.scenario);
    requireBuildablePlant(scenario);
    rig = scenario.rig;
    true_rig = scenario.plant_rig;
    plant = scenario.plant;
  }
  const double current = options.current_a.value_or(rig.coils.max_current_a);
  if (std::abs(current) > rig.coils.max_current_a) {
    throw InputError(
        fmt::format("the measuring current (--current-a) exceeds the rig's limit of {:g} A", rig.coils.max_current_a));
  }
  const Plant truth(true_rig, plant, PlantState{});
  const std::vector<FieldSample> samples = simulateMeasurements(truth.trueFieldMap(), current, options);
  writeMeasurements(options.out, samples, options.with_gradients);
  log << "wrote " << samples.size() << " readings (" << samples.size() / kNumCoils << " positions x " << kNumCoils
      << " coils at " << current << " A) of rig '" << rig.name << "' (plant seed " << plant.seed << ") to "
      << options.out << "\n";
  log << "these are simulated readings of the simulated plant, not of a real rig: measure a real rig with a Hall probe "
         "(docs/calibration.md, \"Measuring a real rig\")\n";
  return samples.size();
}

}  // namespace ferro::app
