// The task layer's planning, which runs inside the cycle in which a step ends (docs/tasks.md):
// a plan for the paper's sort (eight objects, three piles) and for a sort round a wall and a
// post, from where the scenarios start; and one route round a wall on the planner's grid.

#include <benchmark/benchmark.h>

#include <string>

#include "ferro/app/scenario.hpp"
#include "ferro/tasks/task_planner.hpp"

namespace ferro {
namespace {

void planFrom(benchmark::State& state, const std::string& file) {
  const app::Scenario scenario = app::loadScenario(std::string(FERRO_SCENARIO_DIR) + "/" + file);
  const tasks::TaskGoals goals(scenario.scene, scenario.manipulation);
  tasks::TaskPlanner planner(scenario.rig, scenario.scene, goals, tasks::TaskSettings());
  tasks::ObjectPositions at{};
  std::array<bool, kMaxObjects> seen{};
  for (std::size_t i = 0; i < scenario.initial_objects.size(); ++i) {
    at[i] = scenario.initial_objects[i];
    seen[i] = true;
  }
  const std::array<int, kMaxObjects> attempts{};
  for (auto _ : state) {
    tasks::Plan plan = planner.plan(scenario.initial_droplet, at, seen, attempts);
    benchmark::DoNotOptimize(plan);
  }
}

void BM_TaskPlan(benchmark::State& state) { planFrom(state, "manip-sort-piles.yaml"); }
BENCHMARK(BM_TaskPlan)->Unit(benchmark::kMillisecond);

void BM_TaskPlanAroundObstacles(benchmark::State& state) { planFrom(state, "manip-sort-obstacles.yaml"); }
BENCHMARK(BM_TaskPlanAroundObstacles)->Unit(benchmark::kMillisecond);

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
