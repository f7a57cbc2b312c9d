// Field calibration: the fit of a paper-sized measurement (IV.A: a 10 cm × 10 cm grid, here at
// 5 mm, five coils) and the calibrated map's evaluation, which sits in the NMPC's inner loop.

#include <benchmark/benchmark.h>

#include "ferro/model/field_fit.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "field_jet_loop.hpp"

namespace {

using namespace ferro;

/// Noise-free readings of the analytic paper map on the 10 cm grid at 5 mm, within `reach_m`
/// of the centre (the full square when it exceeds the corners' 71 mm).
std::vector<FieldSample> paperGrid(double reach_m) {
  const MonopoleFieldMap truth = MonopoleFieldMap::fromRig(loadRig("paper"));
  std::vector<FieldSample> samples;
  FieldJet jet;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) {
      const Vec2 p = Vec2(i, j) * 5e-3;
      if (p.norm() > reach_m) continue;
      truth.evaluate(p, 0, jet);
      for (int c = 0; c < kNumCoils; ++c) samples.push_back({p, c, 2.5, jet.b.col(c) * 2.5, std::nullopt});
    }
  }
  return samples;
}

/// Args: knot spacing [mm], reach [mm] (100 = the whole square, 441 points per coil; 45 = the
/// `ferro measure-field` default, 253 points per coil).
void BM_CalibrationFit(benchmark::State& state) {
  const std::vector<FieldSample> samples = paperGrid(static_cast<double>(state.range(1)) * 1e-3);
  FieldFitSettings settings;
  settings.knot_spacing_m = static_cast<double>(state.range(0)) * 1e-3;
  for (auto _ : state) {
    const CalibratedFieldMap map = fitFieldMap(samples, settings);
    benchmark::DoNotOptimize(map.coefficients().data());
  }
  state.counters["samples"] = static_cast<double>(samples.size());
}
BENCHMARK(BM_CalibrationFit)->Args({10, 100})->Args({10, 45})->Args({5, 100})->Unit(benchmark::kMillisecond);

void BM_CalibratedFieldJet(benchmark::State& state) { bench::evaluateFieldJets(state, fitFieldMap(paperGrid(0.045))); }
BENCHMARK(BM_CalibratedFieldJet)->DenseRange(0, 3);

}  // namespace
