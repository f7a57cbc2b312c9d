// Manipulation tasks (issue 15, docs/tasks.md): sort, arrange and separate read into the task
// layer's description, and every task that cannot be meant refused naming file, key and what was
// expected — a goal inside a wall, a target outside the dish or the camera's view, an id that is no
// object.

#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include "app/test_support.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/config_error.hpp"

namespace ferro::app {
namespace {

const char* const kSort = R"(name: sort
duration_s: 2
task:
  kind: sort
  goals:
    - {region: {center_mm: [-12, -12], radius_mm: 4}, select: {colour: red}}
    - {region: {center_mm: [12, -12], radius_mm: 4}, select: {diameter_mm: [2.5, 4.0], shape: disc}}
  speed_mm_s: 1.5
initial: {droplet_mm: [10, 10]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,   at_mm: [-8, 4]}
  - {id: g1, shape: disc, diameter_mm: 3.0, colour: green, at_mm: [-4, 6]}
  - {id: g2, shape: ball, diameter_mm: 3.0, colour: green, at_mm: [0, 6]}
obstacles:
  - {kind: wall, from_mm: [5, -3], to_mm: [5, 3], thickness_mm: 1.0}
)";

const char* const kArrange = R"(name: arrange
duration_s: 2
task:
  kind: arrange
  targets:
    - {object: r1, to_mm: [-3, -8]}
    - {object: g1, to_mm: [3, -8]}
  tolerance_mm: 0.25
initial: {droplet_mm: [10, 10]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,   at_mm: [-8, 4]}
  - {id: g1, shape: disc, diameter_mm: 3.0, colour: green, at_mm: [-4, 6]}
obstacles:
  - {kind: post, at_mm: [0, -14], diameter_mm: 3.0}
)";

const char* const kSeparate = R"(name: separate
duration_s: 2
task:
  kind: separate
  objects: [a, b]
  min_gap_mm: 2.5
initial: {droplet_mm: [0, 12]}
objects:
  - {id: a, shape: ball, diameter_mm: 2.0, colour: red,  at_mm: [-1, 0]}
  - {id: b, shape: ball, diameter_mm: 2.0, colour: blue, at_mm: [1, 0]}
)";

TEST(TaskSchemaTest, ASortReadsItsGoalsAndSelectorsInSi) {
  const Scenario s = parseScenario(kSort, "sort.yaml");
  EXPECT_EQ(s.task, TaskKind::kManipulate);
  EXPECT_EQ(taskKindName(s), "sort");
  const tasks::ManipulationTask& m = s.manipulation;
  EXPECT_EQ(m.kind, tasks::ManipulationKind::kSort);
  ASSERT_EQ(m.goals.size(), 2u);
  EXPECT_NEAR(m.goals[0].region.center.x(), -12e-3, 1e-15);
  EXPECT_DOUBLE_EQ(m.goals[0].region.radius_m, 4e-3);
  EXPECT_EQ(*m.goals[0].select.colour, ObjectColour::kRed);
  EXPECT_DOUBLE_EQ((*m.goals[1].select.diameter_m)[0], 2.5e-3);
  EXPECT_EQ(*m.goals[1].select.shape, ObjectShape::kDisc);
  EXPECT_DOUBLE_EQ(m.speed_m_s, 1.5e-3);
  // g1 is a 3 mm disc (goal 1); g2 is a ball and goes nowhere.
  EXPECT_TRUE(m.goals[1].select.matches(s.scene.objects[1]));
  EXPECT_FALSE(m.goals[1].select.matches(s.scene.objects[2]));
  // The droplet has no reference of its own: it is held where it starts.
  ASSERT_TRUE(s.path);
  EXPECT_EQ(s.path->length(), 0.0);
}

TEST(TaskSchemaTest, ArrangeAndSeparateNameTheirObjectsById) {
  const Scenario arrange = parseScenario(kArrange, "arrange.yaml");
  ASSERT_EQ(arrange.manipulation.targets.size(), 2u);
  EXPECT_EQ(arrange.manipulation.targets[1].object, 1);
  EXPECT_NEAR(arrange.manipulation.targets[1].to.x(), 3e-3, 1e-15);
  EXPECT_DOUBLE_EQ(arrange.manipulation.tolerance_m, 0.25e-3);
  const Scenario separate = parseScenario(kSeparate, "separate.yaml");
  EXPECT_EQ(separate.manipulation.kind, tasks::ManipulationKind::kSeparate);
  EXPECT_EQ(separate.manipulation.separate, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(separate.manipulation.min_gap_m, 2.5e-3);
}

TEST(TaskSchemaTest, TheShippedManipulationScenariosAreRead) {
  for (const char* name : {"manip-sort-piles", "manip-sort-obstacles", "manip-separate-two", "manip-separate-three",
                           "manip-arrange-row", "manip-poke-slot"}) {
    const Scenario s = loadScenario(std::string(FERRO_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
    EXPECT_EQ(s.task, TaskKind::kManipulate) << name;
  }
}

struct BadTask {
  const char* text;
  std::string from, to, key, expected;
};

void PrintTo(const BadTask& bad, std::ostream* os) { *os << bad.key << ": " << bad.expected; }

class BadTaskTest : public ::testing::TestWithParam<BadTask> {};

TEST_P(BadTaskTest, IsRefusedNamingFileKeyAndWhatWasExpected) {
  const BadTask& bad = GetParam();
  testing::expectScenarioRefused(testing::replaceOnce(bad.text, bad.from, bad.to), bad.key, bad.expected);
}

INSTANTIATE_TEST_SUITE_P(
    Task, BadTaskTest,
    ::testing::Values(
        BadTask{kSort, "kind: sort", "kind: sortt", "task.kind", "track | transport | sort | arrange | separate"},
        // A goal inside the wall: no room for an object clear of it.
        BadTask{kSort, "center_mm: [12, -12], radius_mm: 4", "center_mm: [5, 0], radius_mm: 0.5",
                "task.goals[1].region", "expected room for an object"},
        BadTask{kSort, "center_mm: [-12, -12]", "center_mm: [-40, -12]", "task.goals[0].region.center_mm",
                "inside the dish"},
        BadTask{kSort, "select: {colour: red}", "select: {colour: purple}", "task.goals[0].select.colour",
                "red | green"},
        BadTask{kSort, "diameter_mm: [2.5, 4.0]", "diameter_mm: [4.0, 2.5]", "task.goals[1].select.diameter_mm",
                "a range [smallest, largest]"},
        BadTask{
            kSort,
            "select: {colour: red}}\n    - {region: {center_mm: [12, -12], radius_mm: 4}, select: {diameter_mm: [2.5, 4.0], shape: disc}}",
            "select: {colour: blue}}\n    - {region: {center_mm: [12, -12], radius_mm: 4}, select: {colour: yellow}}",
            "task.goals", "no object matches"},
        BadTask{kSort, "select: {colour: red}", "select: {colour: red, mass_g: 2}", "task.goals[0].select.mass_g",
                "unknown key"},
        BadTask{kSort, "  speed_mm_s: 1.5", "  speed_mm_s: 100", "task.speed_mm_s", "expected a number in"},
        BadTask{kArrange, "{object: g1, to_mm: [3, -8]}", "{object: x9, to_mm: [3, -8]}", "task.targets[1].object",
                "(r1, g1)"},
        BadTask{kArrange, "{object: g1, to_mm: [3, -8]}", "{object: r1, to_mm: [3, -8]}", "task.targets[1].object",
                "one target only"},
        BadTask{kArrange, "to_mm: [3, -8]", "to_mm: [31, 0]", "task.targets[1].to_mm", "within 30 mm"},
        // In the dish but where the camera would not see the droplet that pushes it there whole.
        BadTask{kArrange, "to_mm: [3, -8]", "to_mm: [0, 17]", "task.targets[1].to_mm",
                "±23.16 mm by ±16.12 mm of the centre of the camera's view"},
        BadTask{kSort, "center_mm: [12, -12], radius_mm: 4", "center_mm: [0, 24], radius_mm: 4", "task.goals[1].region",
                "in the camera's view"},
        BadTask{kArrange, "to_mm: [3, -8]", "to_mm: [0.5, -13]", "task.targets[1].to_mm", "overlap obstacles[0]"},
        BadTask{kArrange, "tolerance_mm: 0.25", "tolerance_mm: 0", "task.tolerance_mm", "expected a number in"},
        BadTask{kSeparate, "objects: [a, b]", "objects: [a]", "task.objects", "2 or more"},
        BadTask{kSeparate, "objects: [a, b]", "objects: [a, a]", "task.objects[1]", "names a twice"},
        BadTask{kSeparate, "objects: [a, b]", "objects: [a, c]", "task.objects[1]", "(a, b)"},
        BadTask{kSeparate, "objects:\n  - {id: a",
                "obstacles:\n  - {kind: post, at_mm: [9, 9], diameter_mm: 1}\n"
                "ignored:\n  - {id: a",
                "task.kind", "needs the scene's objects"}));

}  // namespace
}  // namespace ferro::app
