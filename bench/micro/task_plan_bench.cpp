// The task layer's planning, which runs inside the cycle in which a step ends (docs/tasks.md):
// a plan for the paper's sort (eight objects, three piles) and for a sort round a wall and a
// post, from where the scenarios start; and one route round a wall on the planner's grid.

#include <benchmark/benchmark.h>

#include <string>

#include "ferro/app/scenario.hpp"
#include "ferro/tasks/task_planner.hpp"

namespace ferro {
namespace {

/// A plan for the scenario's task with the droplet and the objects where they start, or where
/// `objects_mm` and `droplet_mm` put them.
void planFrom(benchmark::State& state, const std::string& file, const std::vector<Vec2>& objects_mm = {},
              const Vec2* droplet_mm = nullptr) {
  const app::Scenario scenario = app::loadScenario(std::string(FERRO_SCENARIO_DIR) + "/" + file);
  const tasks::TaskGoals goals(scenario.scene, scenario.manipulation);
  tasks::TaskPlanner planner(scenario.rig, scenario.scene, goals, tasks::TaskSettings());
  tasks::ObjectPositions at{};
  std::array<bool, kMaxObjects> seen{};
  for (std::size_t i = 0; i < scenario.initial_objects.size(); ++i) {
    at[i] = objects_mm.empty() ? scenario.initial_objects[i] : Vec2(objects_mm[i] * 1e-3);
    seen[i] = true;
  }
  const Vec2 droplet = droplet_mm != nullptr ? Vec2(*droplet_mm * 1e-3) : scenario.initial_droplet;
  const std::array<int, kMaxObjects> attempts{};
  for (auto _ : state) {
    tasks::Plan plan = planner.plan(droplet, at, seen, attempts);
    benchmark::DoNotOptimize(plan);
  }
}

void BM_TaskPlan(benchmark::State& state) { planFrom(state, "manip-sort-piles.yaml"); }
BENCHMARK(BM_TaskPlan)->Unit(benchmark::kMillisecond);

void BM_TaskPlanAroundObstacles(benchmark::State& state) { planFrom(state, "manip-sort-obstacles.yaml"); }
BENCHMARK(BM_TaskPlanAroundObstacles)->Unit(benchmark::kMillisecond);

// The worst case: nothing can be pushed, poked or room made, every object's every option tried
// (where the NMPC's sort of eight, seed 1 on the paper profile, stuck at 240 s; it plans again
// every second).
void BM_TaskPlanStuckInClutter(benchmark::State& state) {
  const std::vector<Vec2> objects_mm{{-3.20, 1.39}, {4.13, -3.27}, {-4.84, 0.22}, {-3.40, -1.18},
                                     {3.73, 0.49},  {0.86, -3.20}, {-0.70, 1.48}, {-1.80, 10.02}};
  const Vec2 droplet_mm(-5.85, -2.61);
  planFrom(state, "manip-sort-piles.yaml", objects_mm, &droplet_mm);
}
BENCHMARK(BM_TaskPlanStuckInClutter)->Unit(benchmark::kMillisecond);

void BM_RoutePlanner(benchmark::State& state) {
  tasks::RoutePlanner planner(30e-3, tasks::RoutePlannerSettings());
  Obstacle wall;
  wall.kind = Obstacle::Kind::kWall;
  wall.from = Vec2(0, -12e-3);
  wall.to = Vec2(0, 12e-3);
  wall.radius_m = 0.5e-3;
  const std::vector<Obstacle> bodies{wall};
  for (auto _ : state) {
    auto route = planner.plan(Vec2(-10e-3, 0), Vec2(10e-3, 0), 2.5e-3, 1e-3, bodies);
    benchmark::DoNotOptimize(route);
  }
}
BENCHMARK(BM_RoutePlanner)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ferro
