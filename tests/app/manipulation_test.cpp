// End to end (issue 15, docs/tasks.md): each kind of manipulation task on a small scene on the
// simulated rig, with both controllers under the same task layer, and its metrics in
// summary.json — completed, the objects in their goals, none disturbed, every push's cross-track
// error — and a task that cannot be done ending incomplete with its reason.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"

namespace ferro::app {
namespace {

struct SmallTask {
  const char* name;
  const char* yaml;
};

// One object to place beside one to leave alone.
const char* const kArrange = R"(name: small-arrange
duration_s: 50
task:
  kind: arrange
  targets: [{object: r1, to_mm: [6, -2]}]
initial: {droplet_mm: [-10, 0]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,  at_mm: [0, 0]}
  - {id: b1, shape: ball, diameter_mm: 2.0, colour: blue, at_mm: [2, 6]}
plant: {seed: 3}
)";

// Two objects into one pile, a third (green) left where it is.
const char* const kSort = R"(name: small-sort
duration_s: 90
task:
  kind: sort
  goals: [{region: {center_mm: [-10, -8], radius_mm: 4}, select: {colour: red}}]
initial: {droplet_mm: [6, 10]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,   at_mm: [0, 0]}
  - {id: r2, shape: disc, diameter_mm: 2.5, colour: red,   at_mm: [4, -3]}
  - {id: g1, shape: ball, diameter_mm: 2.0, colour: green, at_mm: [-4, 4]}
plant: {seed: 3}
)";

const char* const kSeparate = R"(name: small-separate
duration_s: 30
task: {kind: separate, objects: [a, b], min_gap_mm: 2.0}
initial: {droplet_mm: [0, 12]}
objects:
  - {id: a, shape: ball, diameter_mm: 2.0, colour: red,  at_mm: [-1, 0]}
  - {id: b, shape: ball, diameter_mm: 2.0, colour: blue, at_mm: [1, 0]}
plant: {seed: 3}
)";

// Out of the slot into the pile just beyond its end.
const char* const kPoke = R"(name: small-poke
duration_s: 60
task:
  kind: sort
  goals: [{region: {center_mm: [11, 0], radius_mm: 3}}]
initial: {droplet_mm: [-15, 8]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red, at_mm: [1, 0]}
obstacles:
  - {kind: wall, from_mm: [-6, 2.2], to_mm: [6, 2.2], thickness_mm: 1.0}
  - {kind: wall, from_mm: [-6, -2.2], to_mm: [6, -2.2], thickness_mm: 1.0}
plant: {seed: 3}
)";

nlohmann::json run(const SmallTask& task, const std::string& controller) {
  SimulationOptions options;
  options.controller = controller;
  options.camera = false;
  options.out_dir = testing::freshDir(std::string(task.name) + "_" + controller).string();
  return runSimulation(parseScenario(task.yaml, std::string(task.name) + ".yaml"), options).summary;
}

class ManipulationTest : public ::testing::TestWithParam<std::tuple<SmallTask, const char*>> {};

TEST_P(ManipulationTest, CompletesWithEveryObjectInItsGoal) {
  const auto& [task, controller] = GetParam();
  const nlohmann::json s = run(task, controller);
  EXPECT_TRUE(s["completed"].get<bool>()) << s["stop_message"] << " " << s["task_failure"];
  EXPECT_EQ(s["objects_done"], s["objects_total"]);
  // The NMPC keeps clear of what it is not pushing; the paper's PID knows nothing of it and may
  // touch a neighbour (the study counts how often).
  if (std::string(controller) == "nmpc") {
    EXPECT_EQ(s["disturbed"].get<int>(), 0) << s["objects"].dump();
  }
  EXPECT_EQ(s["stop"], "completed");
  EXPECT_TRUE(s["time_to_complete_s"].is_number());
  ASSERT_FALSE(s["pushes"].empty());
  // Every push and sweep ended, and says how; the completing one did what it was for.
  ASSERT_GE(s["step_ends"].size(), s["pushes"].size());
  bool a_push_done = false;
  for (const nlohmann::json& e : s["step_ends"]) {
    a_push_done = a_push_done || ((e["kind"] == "push" || e["kind"] == "sweep") && e["how"] == "done");
  }
  EXPECT_TRUE(a_push_done) << s["step_ends"].dump();
  for (const nlohmann::json& o : s["objects"]) {
    if (o["concerned"].get<bool>()) {
      EXPECT_TRUE(o["in_goal"].get<bool>()) << o.dump();
    }
  }
  for (const nlohmann::json& p : s["pushes"]) {
    if (p["kind"] == "push" && p["cross_track_max_mm"].is_number()) {
      EXPECT_LT(p["cross_track_max_mm"].get<double>(), 1.5);
    }
  }
  EXPECT_LE(s["max_abs_current_a"].get<double>(), 2.5 + 1e-12);
  EXPECT_TRUE(s["droplet_error_mm"]["rms"].is_null());
}

std::string caseName(const ::testing::TestParamInfo<std::tuple<SmallTask, const char*>>& info) {
  return std::string(std::get<0>(info.param).name).substr(6) + "_" + std::get<1>(info.param);
}

INSTANTIATE_TEST_SUITE_P(EachKindBothControllers, ManipulationTest,
                         ::testing::Combine(::testing::Values(SmallTask{"small-arrange", kArrange},
                                                              SmallTask{"small-sort", kSort},
                                                              SmallTask{"small-separate", kSeparate}),
                                            ::testing::Values("nmpc", "pid")),
                         caseName);
// The poke with the NMPC only: the paper's PID knows nothing of the walls, and its push of the
// ball from the slot's corner runs the droplet into the wall's end (docs/tasks.md, "Weak").
INSTANTIATE_TEST_SUITE_P(Poke, ManipulationTest,
                         ::testing::Combine(::testing::Values(SmallTask{"small-poke", kPoke}),
                                            ::testing::Values("nmpc")),
                         caseName);

TEST(ManipulationSummaryTest, ATaskThatCannotBeDoneEndsIncompleteWithItsReason) {
  // The ball sits in a closed box: no way in, round or stretched.
  const SmallTask boxed{"small-boxed", R"(name: small-boxed
duration_s: 4
task:
  kind: arrange
  targets: [{object: r1, to_mm: [10, 0]}]
initial: {droplet_mm: [-12, 0]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red, at_mm: [0, 0]}
obstacles:
  - {kind: wall, from_mm: [-3, -3], to_mm: [3, -3], thickness_mm: 1.0}
  - {kind: wall, from_mm: [3, -3], to_mm: [3, 3], thickness_mm: 1.0}
  - {kind: wall, from_mm: [3, 3], to_mm: [-3, 3], thickness_mm: 1.0}
  - {kind: wall, from_mm: [-3, 3], to_mm: [-3, -3], thickness_mm: 1.0}
plant: {seed: 3}
)"};
  const nlohmann::json s = run(boxed, "pid");
  EXPECT_FALSE(s["completed"].get<bool>());
  EXPECT_EQ(s["stop"], "incomplete");
  EXPECT_EQ(s["task_status"], "stuck");
  EXPECT_NE(s["task_failure"].get<std::string>().find("r1"), std::string::npos) << s["task_failure"];
  EXPECT_NE(s["stop_message"].get<std::string>().find("0 of 1 objects"), std::string::npos) << s["stop_message"];
  EXPECT_EQ(s["objects_done"].get<int>(), 0);
  EXPECT_TRUE(s["time_to_complete_s"].is_null());
}

}  // namespace
}  // namespace ferro::app
