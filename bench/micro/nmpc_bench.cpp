// One NMPC solve, cold and warm, for several horizons (design §9). Warm solves follow the
// paper's circle on the controller's own model, so every solve starts from the previous plan.

#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/mpc/nmpc.hpp"

namespace {

using namespace ferro;

/// Move-blocked grids of 0.5 s and longer: n20 intervals of 20 ms, then 40 ms, then 60 ms.
mpc::NmpcSettings settingsFor(int n20, int n40, int n60) {
  mpc::NmpcSettings s;
  s.steps_s.clear();
  for (int i = 0; i < n20; ++i) s.steps_s.push_back(0.02);
  for (int i = 0; i < n40; ++i) s.steps_s.push_back(0.04);
  for (int i = 0; i < n60; ++i) s.steps_s.push_back(0.06);
  // Benchmarks measure the solve, not the budget.
  s.time_budget_s = 1.0;
  return s;
}

struct Setup {
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  std::shared_ptr<const control::Path> path{control::makeCircle(Vec2::Zero(), 0.0132, 0.2, 0.0, 0.0)};
};

control::DeformationSpec deformation(bool tangential) {
  control::DeformationSpec d;
  if (tangential) {
    d.mode = control::DeformationMode::kTangential;
    d.sigma = 2.0;
  }
  return d;
}

void BM_NmpcWarmSolve(benchmark::State& state) {
  Setup s;
  const mpc::NmpcSettings settings =
      settingsFor(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), static_cast<int>(state.range(2)));
  mpc::Nmpc nmpc(s.rig, s.map, control::Reference(s.path, deformation(state.range(3) != 0)), settings);
  const Actuation actuation(s.map, s.rig.droplet.forceCoefficient());
  const DropletDynamics dynamics(s.rig.droplet.massKg(), s.rig.droplet.drag_n_s_per_m);
  DropletState x{s.path->sample(0.0).position, Vec2::Zero()};
  ActuationData data;
  double t = 0.0;
  long iterations = 0;
  auto advance = [&]() {
    Estimate e;
    e.t_s = t;
    e.droplet_position = x.position;
    e.droplet_velocity = x.velocity;
    const control::Command& c = nmpc.step(e, t);
    actuation.evaluate(x.position, c.currents, 0, data);
    x = dynamics.step(x, data.force, s.rig.cycle_s);
    t += s.rig.cycle_s;
    return c.iterations;
  };
  for (int k = 0; k < 10; ++k) advance();  // past the cold start
  for (auto _ : state) iterations += advance();
  state.counters["iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["horizon_s"] = [&] {
    double h = 0.0;
    for (double step : settings.steps_s) h += step;
    return h;
  }();
}

void BM_NmpcColdSolve(benchmark::State& state) {
  Setup s;
  const mpc::NmpcSettings settings =
      settingsFor(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), static_cast<int>(state.range(2)));
  Estimate e;
  e.droplet_position = s.path->sample(0.0).position;
  for (auto _ : state) {
    state.PauseTiming();
    auto nmpc = std::make_unique<mpc::Nmpc>(s.rig, s.map, control::Reference(s.path, deformation(state.range(3) != 0)),
                                            settings);
    state.ResumeTiming();
    benchmark::DoNotOptimize(nmpc->step(e, 0.0).currents);
  }
}

// Arguments: intervals of 20, 40 and 60 ms, and deformation (0 none, 1 tangential).
void horizons(benchmark::internal::Benchmark* b) {
  b->Args({4, 4, 5, 0})  // 0.54 s, the default grid
      ->Args({4, 4, 5, 1})
      ->Args({25, 0, 0, 0})  // 0.5 s at the cycle, no blocking
      ->Args({4, 4, 10, 0})  // 0.84 s
      ->Args({8, 8, 10, 1})  // 1.08 s
      ->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_NmpcWarmSolve)->Apply(horizons);
BENCHMARK(BM_NmpcColdSolve)->Apply(horizons)->Iterations(20);

}  // namespace
