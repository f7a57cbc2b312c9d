// Scenes with many objects (issue 15): the `objects:` and `obstacles:` schema, `ball:` as the one
// red ball "ball", and every bad value refused naming file, key and what was expected.

#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include "app/test_support.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/config_error.hpp"

namespace ferro::app {
namespace {

const char* const kScene = R"(name: scene
duration_s: 2
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 20, speed_mm_s: 2}
initial: {droplet_mm: [10, 0]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,   at_mm: [-8, 4]}
  - {id: g1, shape: disc, diameter_mm: 3.0, colour: green, at_mm: [-4, 6]}
obstacles:
  - {kind: wall, from_mm: [5, -3], to_mm: [5, 8], thickness_mm: 1.0}
  - {kind: post, at_mm: [0, -10], diameter_mm: 3.0}
)";

const char* const kTransport = R"(name: t
duration_s: 2
task:
  kind: transport
  path: {kind: line, from_mm: [-6, 0], to_mm: [6, 0], speed_mm_s: 1}
initial: {droplet_mm: [-11, 0], ball_mm: [-6, 0]}
)";

TEST(SceneSchemaTest, ReadsObjectsAndObstaclesInSi) {
  const Scenario s = parseScenario(kScene, "scene.yaml");
  ASSERT_EQ(s.scene.objects.size(), 2u);
  ASSERT_EQ(s.initial_objects.size(), 2u);
  EXPECT_EQ(s.scene.objects[0].id, "r1");
  EXPECT_EQ(s.scene.objects[1].shape, ObjectShape::kDisc);
  EXPECT_EQ(s.scene.objects[1].colour, ObjectColour::kGreen);
  EXPECT_DOUBLE_EQ(s.scene.objects[1].diameter_m, 3e-3);
  EXPECT_NEAR(s.initial_objects[1].y(), 6e-3, 1e-15);
  EXPECT_EQ(s.scene.indexOf("g1"), 1);
  EXPECT_EQ(s.scene.indexOf("nobody"), -1);
  ASSERT_EQ(s.scene.obstacles.size(), 2u);
  EXPECT_EQ(s.scene.obstacles[0].kind, Obstacle::Kind::kWall);
  EXPECT_DOUBLE_EQ(s.scene.obstacles[0].radius_m, 0.5e-3);
  EXPECT_EQ(s.scene.obstacles[1].kind, Obstacle::Kind::kPost);
  EXPECT_DOUBLE_EQ(s.scene.obstacles[1].radius_m, 1.5e-3);
  // Object 0 is the one the one-ball interfaces speak of.
  EXPECT_TRUE(s.has_ball);
  EXPECT_EQ(s.initial_ball, s.initial_objects[0]);
}

TEST(SceneSchemaTest, DragAndFrictionScaleWithSizeAndShapeFromTheRigsBall) {
  const Scenario s = parseScenario(kScene, "scene.yaml");
  const BallSettings& ball = s.rig.ball;
  // r1 has the rig ball's 2 mm: its values; g1 is a 3 mm disc.
  EXPECT_DOUBLE_EQ(s.scene.objects[0].drag_n_s_per_m, ball.drag_n_s_per_m);
  EXPECT_DOUBLE_EQ(s.scene.objects[0].friction_n, ball.friction_n);
  EXPECT_NEAR(s.scene.objects[1].drag_n_s_per_m, 1.5 * ball.drag_n_s_per_m, 1e-18);
  EXPECT_NEAR(s.scene.objects[1].friction_n, 2.25 * ball.friction_n, 1e-20);
  const Scenario given = parseScenario(
      testing::replaceOnce(kScene, "colour: green,", "colour: green, drag_n_s_per_m: 0.001, friction_n: 0.0,"),
      "scene.yaml");
  EXPECT_DOUBLE_EQ(given.scene.objects[1].drag_n_s_per_m, 1e-3);
  EXPECT_DOUBLE_EQ(given.scene.objects[1].friction_n, 0.0);
}

TEST(SceneSchemaTest, TheBallOfATransportTaskIsOneRedBallCalledBall) {
  const Scenario s = parseScenario(
      testing::replaceOnce(kTransport, "ball_mm: [-6, 0]}", "ball_mm: [-6, 0]}\nball: {diameter_mm: 3}"), "t.yaml");
  ASSERT_EQ(s.scene.objects.size(), 1u);
  EXPECT_EQ(s.scene.objects[0].id, "ball");
  EXPECT_EQ(s.scene.objects[0].colour, ObjectColour::kRed);
  EXPECT_DOUBLE_EQ(s.scene.objects[0].diameter_m, 3e-3);
  EXPECT_DOUBLE_EQ(s.scene.objects[0].drag_n_s_per_m, s.rig.ball.drag_n_s_per_m);
  EXPECT_EQ(s.initial_objects[0], s.initial_ball);
  // Other objects join it after it; a transport task without ball_mm pushes its first object.
  const Scenario more = parseScenario(
      std::string(kTransport) + "objects:\n  - {id: y1, shape: ball, diameter_mm: 2, colour: yellow, at_mm: [5, 9]}\n",
      "t.yaml");
  ASSERT_EQ(more.scene.objects.size(), 2u);
  EXPECT_EQ(more.scene.objects[1].id, "y1");
  const Scenario first = parseScenario(
      testing::replaceOnce(kTransport, ", ball_mm: [-6, 0]}",
                           "}\nobjects:\n  - {id: w1, shape: disc, diameter_mm: 2, colour: white, at_mm: [-6, 0]}"),
      "t.yaml");
  EXPECT_EQ(first.scene.objects[0].id, "w1");
  EXPECT_TRUE(first.has_ball);
  EXPECT_NEAR(first.initial_ball.x(), -6e-3, 1e-15);
}

TEST(SceneSchemaTest, ObjectsMayStartTouching) {
  // r1 at (-8, 4) with radius 1 and g1 with radius 1.5: 2.5 mm apart touches.
  EXPECT_NO_THROW(parseScenario(testing::replaceOnce(kScene, "at_mm: [-4, 6]", "at_mm: [-5.5, 4]"), "scene.yaml"));
  EXPECT_NO_THROW(parseScenario(testing::replaceOnce(kScene, "at_mm: [-4, 6]", "at_mm: [-5.54, 4]"), "scene.yaml"));
}

struct BadScene {
  std::string from, to, key, expected;
};

void PrintTo(const BadScene& bad, std::ostream* os) { *os << bad.key << ": " << bad.expected; }

class BadSceneTest : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, IsRefusedNamingFileKeyAndWhatWasExpected) {
  const BadScene& bad = GetParam();
  testing::expectScenarioRefused(testing::replaceOnce(kScene, bad.from, bad.to), bad.key, bad.expected);
}

std::string elevenObjects() {
  std::string list;
  for (int i = 0; i < 11; ++i) {
    list += "  - {id: o" + std::to_string(i) + ", shape: ball, diameter_mm: 1, colour: blue, at_mm: [" +
            std::to_string(-20 + 3 * i) + ", -20]}\n";
  }
  return list;
}

INSTANTIATE_TEST_SUITE_P(
    Scene, BadSceneTest,
    ::testing::Values(
        BadScene{"id: g1", "id: r1", "objects[1].id", "expected a unique id"},
        BadScene{"id: g1", "id: ../g1", "objects[1].id", "expected a name"},
        BadScene{"colour: green", "colour: purple", "objects[1].colour", "red | green | blue | yellow | white"},
        BadScene{"shape: disc", "shape: cube", "objects[1].shape", "ball | disc"},
        BadScene{"diameter_mm: 3.0, colour", "diameter_mm: 5.0, colour", "objects[1].diameter_mm", "[1, 4]"},
        BadScene{"diameter_mm: 3.0, colour", "diameter_mm: 0.5, colour", "objects[1].diameter_mm", "[1, 4]"},
        BadScene{"at_mm: [-4, 6]", "at_mm: [-34, 0]", "objects[1].at_mm", "wholly inside the dish"},
        BadScene{"at_mm: [-4, 6]", "at_mm: [-5.6, 4]", "objects[1].at_mm", "overlap by"},
        BadScene{"at_mm: [-4, 6]", "at_mm: [7, 0]", "objects[1].at_mm", "clear of the droplet"},
        BadScene{"at_mm: [-4, 6]", "at_mm: [6, 2]", "objects[1].at_mm", "overlaps obstacles[0]"},
        BadScene{"colour: green,", "colour: green, mass_g: 1,", "objects[1].mass_g", "unknown key"},
        BadScene{"  - {id: r1", elevenObjects() + "  - {id: r1", "objects", "expected 1 to 10 objects"},
        BadScene{"objects:\n  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,   at_mm: [-8, 4]}\n"
                 "  - {id: g1, shape: disc, diameter_mm: 3.0, colour: green, at_mm: [-4, 6]}\n",
                 "objects: []\n", "objects", "expected 1 to 10 objects"},
        BadScene{"  - {id: r1", "  - [r1]\n  - {id: r1", "objects[0]", "expected a mapping"},
        BadScene{"kind: wall", "kind: fence", "obstacles[0].kind", "wall | post"},
        BadScene{"to_mm: [5, 8]", "to_mm: [5, -3]", "obstacles[0].to_mm", "different from from_mm"},
        BadScene{"to_mm: [5, 8]", "to_mm: [5, 40]", "obstacles[0].to_mm", "wholly inside the dish"},
        BadScene{"thickness_mm: 1.0", "thickness_mm: 0", "obstacles[0].thickness_mm", "expected a number in"},
        BadScene{"at_mm: [0, -10], diameter_mm: 3.0", "at_mm: [9, -1], diameter_mm: 3.0", "initial.droplet_mm",
                 "clear of obstacles[1]"},
        BadScene{"initial: {droplet_mm: [10, 0]}", "initial: {droplet_mm: [10, 0], ball_mm: [0, 0]}", "initial.ball_mm",
                 "only transport tasks have a ball"}));

}  // namespace
}  // namespace ferro::app
