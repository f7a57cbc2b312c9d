// The one-ball rig is the scene of one red ball (issue 15): a simulated rig given that scene
// explicitly and one given only a state with a ball (as every one-ball caller does) run bit for
// bit alike — plant, rendered frames, tracker and estimator.

#include <gtest/gtest.h>

#include "ferro/estimation/estimator.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/sim/sim_rig.hpp"

namespace ferro::sim {
namespace {

TEST(OneBallScene, ARigWithTheSceneOfOneRedBallRunsExactlyAsTheOneBallRig) {
  const Rig rig = loadRig("paper");
  PlantState legacy;
  legacy.droplet_position = Vec2(-4e-3, 0.0);
  legacy.has_ball = true;
  legacy.ball_position = Vec2(0.5e-3, 0.3e-3);
  PlantState scened;
  scened.droplet_position = legacy.droplet_position;
  scened.object_count = 1;
  scened.objects[0].position = legacy.ball_position;
  SimRig one(rig, PlantSettings{}, legacy, SimRigSettings{});
  SimRig scene(rig, PlantSettings{}, scened, SimRigSettings{}, oneBallScene(rig));
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  estimation::Estimator e1(rig, map), e2(rig, map);
  Currents pull = Currents::Zero();
  pull(0) = 1.2;
  for (long k = 1; k <= 60; ++k) {
    for (SimRig* sim : {&one, &scene}) {
      sim->driver().send(pull);
      sim->waitForCycle(k);
      ASSERT_TRUE(sim->source().grab(sim->now()));
    }
    const estimation::Observation o1 = one.source().track();
    const estimation::Observation& o2 = scene.source().track();
    ASSERT_EQ(one.state().ball_position, scene.state().ball_position) << k;
    ASSERT_EQ(one.state().droplet_position, scene.state().droplet_position) << k;
    ASSERT_EQ(o1.droplet_position, o2.droplet_position) << k;
    ASSERT_EQ(o1.ball_found, o2.ball_found) << k;
    ASSERT_EQ(o1.ball_position, o2.ball_position) << k;
    // The scene's tracker reports its one object too, as the ball.
    ASSERT_EQ(o2.object_count, 1);
    ASSERT_EQ(o2.objects[0].position, o2.ball_position);
    e1.correct(o1);
    e2.correct(o2);
    const Estimate a = e1.estimate(one.now());
    const Estimate& b = e2.estimate(scene.now());
    ASSERT_EQ(a.ball_position, b.ball_position) << k;
    ASSERT_EQ(a.droplet_position, b.droplet_position) << k;
  }
  EXPECT_GT(one.state().ball_position.x(), 1e-3) << "the droplet never pushed the ball";
}

}  // namespace
}  // namespace ferro::sim
