// The closed loop's other stages, and every controller's step on every paper scenario (design
// §9). BM_ControllerStep is registered at start-up for each scenarios/paper-*.yaml and each
// controller that can do its task, so scenarios that come later (the ball-transport ones)
// are timed without touching this file:
//   build/bench/ferro_bench_micro --benchmark_filter=ControllerStep
//   build/bench/ferro_bench_micro --benchmark_out=micro.json --benchmark_out_format=json

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "ferro/app/controllers.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/estimation/estimator.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"

namespace {

using namespace ferro;

/// Cycles run before timing starts: the NMPC's cold start is not a step of the loop.
constexpr int kWarmupCycles = 10;

PlantState initialState(const app::Scenario& s) {
  PlantState initial;
  initial.droplet_position = s.initial_droplet;
  initial.has_ball = s.has_ball;
  initial.ball_position = s.initial_ball;
  return initial;
}

/// One controller step in the closed loop on the plant (true state as the estimate, no
/// camera); only the step is timed. At the scenario's end the plant and controller start over.
void controllerStep(benchmark::State& state, const std::string& file, const std::string& controller) {
  const app::Scenario scenario = app::loadScenario(file);
  app::ControllerBundle bundle = app::makeController(controller, scenario, app::ControllerSettings{});
  const double cycle_s = scenario.rig.cycle_s;
  auto plant = std::make_unique<Plant>(scenario.rig, scenario.plant, initialState(scenario));
  double t = 0.0;
  long iterations = 0;
  auto cycle = [&]() {
    const auto start = std::chrono::steady_clock::now();
    const control::Command& command = bundle.controller->step(exactEstimate(plant->state()), t);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    iterations += command.iterations;
    plant->step(command.currents, cycle_s);
    t += cycle_s;
    if (t > scenario.duration_s) {
      plant = std::make_unique<Plant>(scenario.rig, scenario.plant, initialState(scenario));
      bundle.controller->reset();
      t = 0.0;
    }
    return seconds;
  };
  for (int k = 0; k < kWarmupCycles; ++k) cycle();
  iterations = 0;
  for (auto _ : state) state.SetIterationTime(cycle());
  state.counters["iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

/// Registers BM_ControllerStep/<scenario>/<controller> for the paper scenarios.
bool registerControllerSteps() {
  namespace fs = std::filesystem;
  const fs::path dir = FERRO_SCENARIO_DIR;
  if (!fs::is_directory(dir)) return false;
  std::vector<std::string> files;
  try {
    files = app::scenarioFiles(dir.string(), {"paper-"}, "");
  } catch (const std::invalid_argument&) {
    return false;  // no paper scenarios: nothing to register
  }
  for (const std::string& file : files) {
    const app::Scenario scenario = app::loadScenario(file);
    for (const std::string& controller : app::controllerNames()) {
      try {
        app::makeController(controller, scenario, app::ControllerSettings{});
      } catch (const std::invalid_argument&) {
        continue;  // this controller cannot do the scenario's task
      }
      benchmark::RegisterBenchmark(("BM_ControllerStep/" + scenario.name + "/" + controller).c_str(), controllerStep,
                                   file, controller)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  return true;
}
const bool kControllerStepsRegistered = registerControllerSteps();

/// One 20 ms cycle of the high-fidelity plant (sub-steps, footprint force, coil lag), with the
/// ball pushed along (argument 1) or without.
void BM_PlantCycle(benchmark::State& state) {
  const Rig rig = loadRig("paper");
  PlantState initial;
  initial.droplet_position = Vec2(0.0132, 0.0);
  initial.has_ball = state.range(0) != 0;
  initial.ball_position = Vec2(0.0132, 0.0035);
  PlantSettings settings;
  Plant plant(rig, settings, initial);
  Currents c;
  c << 0.8, -0.4, 0.2, 0.3, -0.6;
  for (auto _ : state) {
    plant.step(c, rig.cycle_s);
    benchmark::DoNotOptimize(plant.state().droplet_position.data());
    c = -c;  // back and forth: the droplet stays in the workspace
  }
}
BENCHMARK(BM_PlantCycle)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

/// The estimator's work in one cycle: fold in the frame, record the command, predict.
void BM_EstimatorCycle(benchmark::State& state) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  estimation::Estimator estimator(rig, map);
  estimation::Observation seen;
  seen.lost = false;
  seen.confidence = 1.0;
  Currents c;
  c << 0.5, -0.2, 0.1, 0.3, -0.4;
  double t = 0.0;
  for (auto _ : state) {
    seen.t_s = t;
    seen.droplet_position = 0.0132 * Vec2(std::cos(0.2 * t), std::sin(0.2 * t));
    estimator.correct(seen);
    estimator.command(c, t + rig.cycle_s);
    benchmark::DoNotOptimize(estimator.estimate(t + rig.cycle_s).droplet_position.data());
    t += rig.cycle_s;
  }
}
BENCHMARK(BM_EstimatorCycle)->Unit(benchmark::kMicrosecond);

}  // namespace
