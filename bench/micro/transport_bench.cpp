// One solve of the transport NMPC (design §9, "with the ball"), cold and warm. Warm solves push
// the ball along the paper's line on the plant (its true state as the estimate), so every
// solve starts from the previous plan with the droplet pressing on the ball.

#include <memory>

#include <benchmark/benchmark.h>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/mpc/transport_nmpc.hpp"

namespace {

using namespace ferro;

struct TransportSetup {
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  std::shared_ptr<const control::Path> line{control::makeLine(Vec2(-10e-3, 0.0), Vec2(10e-3, 0.0), 1.111e-3)};
  mpc::NmpcSettings settings = [] {
    mpc::NmpcSettings s;
    // Benchmarks measure the solve, not the budget.
    s.time_budget_s = 1.0;
    return s;
  }();
};

PlantState behindTheBall() {
  PlantState initial;
  // Straight behind the ball, a little short of the NMPC's staging point, so that it pushes
  // within the warm-up.
  initial.droplet_position = Vec2(-14e-3, 0.0);
  initial.has_ball = true;
  initial.ball_position = Vec2(-10e-3, 0.0);
  return initial;
}

void BM_TransportWarmSolve(benchmark::State& state) {
  TransportSetup s;
  mpc::TransportNmpc nmpc(s.rig, s.map, oneBallScene(s.rig), s.line, s.settings, mpc::TransportSettings{});
  Plant plant(s.rig, PlantSettings{}, behindTheBall());
  long iterations = 0;
  long pushing = 0;
  auto advance = [&]() {
    const control::Command& c = nmpc.step(exactEstimate(plant.state()), plant.state().t_s);
    plant.step(c.currents, s.rig.cycle_s);
    return c.iterations;
  };
  // Past the cold start and into contact.
  for (int k = 0; k < 100; ++k) advance();
  for (auto _ : state) {
    iterations += advance();
    pushing += nmpc.mode() == mpc::TransportNmpc::Mode::kPush ? 1 : 0;
  }
  state.counters["iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["pushing"] = benchmark::Counter(static_cast<double>(pushing), benchmark::Counter::kAvgIterations);
}

void BM_TransportColdSolve(benchmark::State& state) {
  TransportSetup s;
  const Estimate e = exactEstimate(behindTheBall());
  for (auto _ : state) {
    state.PauseTiming();
    auto nmpc = std::make_unique<mpc::TransportNmpc>(s.rig, s.map, oneBallScene(s.rig), s.line, s.settings,
                                                     mpc::TransportSettings{});
    state.ResumeTiming();
    benchmark::DoNotOptimize(nmpc->step(e, 0.0).currents);
  }
}

BENCHMARK(BM_TransportWarmSolve)->Unit(benchmark::kMillisecond)->Iterations(1000);
BENCHMARK(BM_TransportColdSolve)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
