// The plant with many objects (issue 15): the droplet's tip pushes touching balls apart, a wall
// stops a pushed ball, an object–object contact conserves what it must, and the one-ball plant
// is the scene of one red ball.

#include <cmath>

#include <gtest/gtest.h>

#include "ferro/model/plant.hpp"

namespace ferro {
namespace {

Rig paperRig() { return loadRig("paper"); }

SceneObject ball(const Rig& rig, const std::string& id, double diameter_m) {
  SceneObject object = sizedObject(rig, ObjectShape::kBall, diameter_m);
  object.id = id;
  return object;
}

PlantState startWith(const Vec2& droplet, std::initializer_list<Vec2> objects) {
  PlantState s;
  s.droplet_position = droplet;
  for (const Vec2& p : objects) s.objects[static_cast<std::size_t>(s.object_count++)].position = p;
  return s;
}

/// Coil 1 of the paper rig sits at 0°: alone, it pulls the droplet towards +x and stretches it
/// along x, tip first.
Currents pullTowardsPlusX() {
  Currents c = Currents::Zero();
  c(0) = 1.5;
  return c;
}

TEST(PlantObjects, TheDropletsTipPushesTwoTouchingBallsApart) {
  const Rig rig = paperRig();
  PlantSettings settings;
  settings.disturbance_force_n = 0.0;
  Scene scene;
  scene.objects = {ball(rig, "a", 2e-3), ball(rig, "b", 2e-3)};
  // Touching at (6, 0) mm, across the droplet's way.
  Plant plant(rig, settings, startWith(Vec2(-1e-3, 0.0), {Vec2(6e-3, 1e-3), Vec2(6e-3, -1e-3)}), scene);
  double gap = 0.0;
  for (int k = 0; k < 300 && plant.state().droplet_position.x() < 6e-3; ++k) plant.step(pullTowardsPlusX(), 0.02);
  const ObjectState& a = plant.state().objects[0];
  const ObjectState& b = plant.state().objects[1];
  gap = (a.position - b.position).norm() - 2e-3;
  EXPECT_GT(plant.state().droplet_position.x(), 5e-3) << "the droplet did not reach the balls";
  EXPECT_GT(gap, 1.5e-3) << "the tip did not separate them";
  // Each is pushed to its own side.
  EXPECT_GT(a.position.y(), 1.5e-3);
  EXPECT_LT(b.position.y(), -1.5e-3);
}

TEST(PlantObjects, ABallPushedAgainstAWallStopsAtIt) {
  const Rig rig = paperRig();
  PlantSettings settings;
  settings.disturbance_force_n = 0.0;
  Scene scene;
  scene.objects = {ball(rig, "a", 2e-3)};
  Obstacle wall;
  wall.kind = Obstacle::Kind::kWall;
  wall.from = Vec2(9e-3, -6e-3);
  wall.to = Vec2(9e-3, 6e-3);
  wall.radius_m = 0.5e-3;
  scene.obstacles = {wall};
  Plant plant(rig, settings, startWith(Vec2(-1e-3, 0.0), {Vec2(3e-3, 0.0)}), scene);
  double farthest = 0.0;
  for (int k = 0; k < 400; ++k) {
    plant.step(pullTowardsPlusX(), 0.02);
    farthest = std::max(farthest, plant.state().objects[0].position.x());
  }
  const double touching = 9e-3 - 0.5e-3 - 1e-3;
  EXPECT_GT(farthest, touching - 0.1e-3) << "the ball never reached the wall";
  EXPECT_LT(farthest, touching + 0.1e-3) << "the ball went into the wall";
  EXPECT_LT(plant.state().objects[0].velocity.norm(), 1e-5);
  // The droplet, stopped by the ball, does not pass the wall either.
  EXPECT_LT(plant.state().droplet_position.x(), 9e-3);
}

TEST(PlantObjects, AnObjectContactConservesTheDragWeightedCentreAndOnlyDissipates) {
  const Rig rig = paperRig();
  PlantSettings settings = reducedPlantSettings();
  Scene scene;
  scene.objects = {ball(rig, "small", 1.5e-3), ball(rig, "large", 3e-3)};
  // Overlapping by 0.03 mm, far from the droplet.
  const Vec2 p1(-10e-3, 10e-3), p2 = p1 + Vec2(0.6, 0.8) * (2.25e-3 - 0.03e-3);
  Plant plant(rig, settings, startWith(Vec2(10e-3, -10e-3), {p1, p2}), scene);
  const double c1 = scene.objects[0].drag_n_s_per_m, c2 = scene.objects[1].drag_n_s_per_m;
  const Vec2 centre = c1 * p1 + c2 * p2;
  double gap = -0.03e-3;
  for (int k = 0; k < 50; ++k) {
    plant.step(Currents::Zero(), 0.01);
    const ObjectState& a = plant.state().objects[0];
    const ObjectState& b = plant.state().objects[1];
    // Equal and opposite forces on over-damped bodies: c1 v1 + c2 v2 = 0.
    EXPECT_LT((c1 * a.velocity + c2 * b.velocity).norm(), 1e-12 * c1 * a.velocity.norm() + 1e-22);
    const double now = (a.position - b.position).norm() - 2.25e-3;
    EXPECT_GE(now, gap - 1e-15) << "the gap closed: the contact put energy in";
    gap = now;
  }
  const Vec2 moved = c1 * plant.state().objects[0].position + c2 * plant.state().objects[1].position;
  EXPECT_LT((moved - centre).norm(), 1e-12 * centre.norm());
  EXPECT_GT(gap, 0.0);
  EXPECT_LT(gap, 0.1e-3);
}

TEST(PlantObjects, WithoutAPushAnObjectStaysPutAndTheRimHoldsIt) {
  const Rig rig = paperRig();
  PlantSettings settings;
  settings.disturbance_force_n = 0.0;
  Scene scene;
  scene.objects = {ball(rig, "a", 2e-3), ball(rig, "b", 4e-3)};
  // b starts touching the rim (dish radius 35 mm).
  Plant plant(rig, settings, startWith(Vec2::Zero(), {Vec2(10e-3, 10e-3), Vec2(0.0, -33e-3)}), scene);
  for (int k = 0; k < 100; ++k) plant.step(Currents::Zero(), 0.02);
  EXPECT_LT((plant.state().objects[0].position - Vec2(10e-3, 10e-3)).norm(), 1e-9);
  EXPECT_LT(plant.state().objects[1].position.norm() + 2e-3, 35e-3 + 1e-5);
}

TEST(PlantObjects, TheOneBallPlantIsTheSceneOfOneRedBall) {
  const Rig rig = paperRig();
  const PlantSettings settings;
  PlantState legacy;
  legacy.droplet_position = Vec2(-4e-3, 0.0);
  legacy.has_ball = true;
  legacy.ball_position = Vec2(0.5e-3, 0.0);
  Plant one(rig, settings, legacy);
  ASSERT_EQ(one.scene().objects.size(), 1u);
  EXPECT_EQ(one.scene().objects[0].id, "ball");
  EXPECT_EQ(one.scene().objects[0].colour, ObjectColour::kRed);
  Plant scened(rig, settings, startWith(legacy.droplet_position, {legacy.ball_position}), oneBallScene(rig));
  for (int k = 0; k < 100; ++k) {
    one.step(pullTowardsPlusX(), 0.02);
    scened.step(pullTowardsPlusX(), 0.02);
  }
  EXPECT_GT(one.state().ball_position.x(), 1e-3) << "the ball was not pushed";
  EXPECT_EQ(one.state().ball_position, scened.state().ball_position);
  EXPECT_EQ(one.state().objects[0].position, one.state().ball_position);
  EXPECT_EQ(one.state().droplet_position, scened.state().droplet_position);
  EXPECT_TRUE(scened.state().has_ball);
}

TEST(PlantObjects, RefusesAStateThatDoesNotMatchItsScene) {
  const Rig rig = paperRig();
  Scene scene;
  scene.objects = {ball(rig, "a", 2e-3), ball(rig, "b", 2e-3)};
  EXPECT_THROW(Plant(rig, PlantSettings{}, startWith(Vec2::Zero(), {Vec2(5e-3, 0.0)}), scene), std::invalid_argument);
}

}  // namespace
}  // namespace ferro
