// One solve of the transport NMPC (design §9, "with the ball"), cold and warm. Warm solves push
// the ball along the paper's line on the plant (its true state as the estimate), so every
// solve starts from the previous plan with the droplet pressing on the ball; also among the
// objects and obstacles of scenarios/many-objects-transport.yaml, which every solve keeps clear
// of (docs/nmpc.md, "Clearance").

#include <memory>
#include <string>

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

/// The ball of behindTheBall() and the nine objects, the wall and the post of
/// scenarios/many-objects-transport.yaml.
Scene manyObjects(const Rig& rig, PlantState& initial) {
  Scene scene = oneBallScene(rig);
  const struct {
    double x_mm, y_mm, diameter_mm;
  } others[] = {{-4, 4.3, 2.0}, {-1, -4.2, 2.0}, {3, 4.6, 2.5},  {-2, -9.5, 3.0}, {9, 7, 2.0},
                {-10, -7, 3.5}, {12, -5, 3.5},   {5, -4.4, 2.0}, {-13, 9, 2.0}};
  initial.object_count = 1;
  initial.objects[0].position = initial.ball_position;
  for (const auto& o : others) {
    SceneObject object = sizedObject(rig, ObjectShape::kBall, o.diameter_mm * 1e-3);
    object.id = "o" + std::to_string(initial.object_count);
    scene.objects.push_back(object);
    initial.objects[static_cast<size_t>(initial.object_count++)].position = Vec2(o.x_mm, o.y_mm) * 1e-3;
  }
  scene.obstacles = {Obstacle{Obstacle::Kind::kWall, Vec2(-7e-3, 9.5e-3), Vec2(6e-3, 9.5e-3), 0.5e-3},
                     Obstacle{Obstacle::Kind::kPost, Vec2(13e-3, 2e-3), Vec2(13e-3, 2e-3), 1.5e-3}};
  return scene;
}

/// Argument 0: the one ball alone; 1: among the many objects.
void BM_TransportWarmSolve(benchmark::State& state) {
  TransportSetup s;
  PlantState initial = behindTheBall();
  const Scene scene = state.range(0) == 0 ? oneBallScene(s.rig) : manyObjects(s.rig, initial);
  mpc::TransportNmpc nmpc(s.rig, s.map, scene, s.line, s.settings, mpc::TransportSettings{});
  Plant plant(s.rig, PlantSettings{}, initial, state.range(0) == 0 ? Scene{} : scene);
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

BENCHMARK(BM_TransportWarmSolve)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1000);
BENCHMARK(BM_TransportColdSolve)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
