// The dish floor in the plant: contact-line pinning of the droplet (held below its stick
// threshold, released above it, harder broadside, patchy over the floor), the floor's slopes
// pushing the ball, and the plant's own drag and ball friction.

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/plant.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro {
namespace {

Rig paperRig() { return loadRig("paper"); }

/// The defaults without the random disturbance: one effect at a time.
PlantSettings quiet() {
  PlantSettings s;
  s.disturbance_force_n = 0.0;
  return s;
}

PlantState atRest(const Vec2& p) {
  PlantState s;
  s.droplet_position = p;
  return s;
}

Currents coil(int index, double current) {
  Currents c = Currents::Zero();
  c[index] = current;
  return c;
}

/// The pull of coil 0 at 1 A on a round droplet at the centre, before it stretches.
double pullAtCentre(const Rig& rig) {
  PlantState s = atRest(Vec2::Zero());
  s.coil_currents = coil(0, 1.0);
  return Plant(rig, quiet(), s).magneticForce().norm();
}

double movedIn(const Rig& rig, const PlantSettings& settings, double seconds, const Currents& currents,
               const PlantState& initial) {
  Plant plant(rig, settings, initial);
  for (double t = 0.0; t < seconds; t += rig.cycle_s) plant.step(currents, rig.cycle_s);
  return (plant.state().droplet_position - initial.droplet_position).norm();
}

TEST(PlantPinning, HoldsTheDropletBelowTheStickThresholdAndReleasesItAbove) {
  const Rig rig = paperRig();
  const double pull = pullAtCentre(rig);
  ASSERT_GT(pull, 1e-6);
  PlantState start = atRest(Vec2::Zero());
  start.coil_currents = coil(0, 1.0);
  PlantSettings s = quiet();
  const double free = movedIn(rig, quiet(), 0.3, coil(0, 1.0), start);
  // Stretched along the pull to sigma(2.6 mT) ≈ 1.8, the droplet is 1/sqrt(1.8) as wide across
  // it as round: a threshold of 3x the pull stays above 2.2x it. The smooth onset lets it creep
  // by ~ w e^(-(F - f) / w) only, here a thousandth of the way it goes free.
  s.pinning_static_force_n = 3.0 * pull;
  s.pinning_sliding_force_n = 0.5 * pull;
  EXPECT_LT(movedIn(rig, s, 0.3, coil(0, 1.0), start), 2e-3 * free);
  // Below the pull the droplet slides, held back by the sliding threshold only.
  s.pinning_static_force_n = 0.5 * pull;
  s.pinning_sliding_force_n = 0.25 * pull;
  const double pinned = movedIn(rig, s, 0.3, coil(0, 1.0), start);
  EXPECT_GT(pinned, 1e-4);
  EXPECT_LT(pinned, free);
  // Sliding fast, it loses about the sliding threshold's share of the pull: moved / free lies
  // between 1 - static/pull and 1 - sliding/pull (with sigma's narrowing making it freer).
  EXPECT_GT(pinned / free, 0.5);
  EXPECT_LT(pinned / free, 0.95);
}

TEST(PlantPinning, AThresholdFallsFromStaticToSlidingWithTheSpeed) {
  const Rig rig = paperRig();
  PlantSettings s = quiet();
  s.pinning_static_force_n = 2e-6;
  s.pinning_sliding_force_n = 5e-7;
  s.pinning_release_speed_m_s = 1e-3;
  const Plant plant(rig, s, atRest(Vec2::Zero()));
  EXPECT_DOUBLE_EQ(plant.pinningForceAt(Vec2::Zero(), 0.0), 2e-6);
  EXPECT_NEAR(plant.pinningForceAt(Vec2::Zero(), 1e-3), 5e-7 + 1.5e-6 / std::exp(1.0), 1e-18);
  EXPECT_NEAR(plant.pinningForceAt(Vec2::Zero(), 0.05), 5e-7, 1e-15);
}

TEST(PlantPinning, ADropletPushedBroadsideIsHeldHarderThanOnePushedAlongItsAxis) {
  // Furmidge: the retention force grows with the width of the contact line across the motion.
  const Rig rig = paperRig();
  const double pull = pullAtCentre(rig);
  PlantSettings s = quiet();
  s.shape_time_constant_s = 1e4;  // the shapes stay as they start
  s.axis_time_constant_s = 1e4;
  s.pinning_static_force_n = pull;
  s.pinning_sliding_force_n = pull;
  PlantState lengthwise = atRest(Vec2::Zero());
  lengthwise.droplet_sigma = 2.5;
  lengthwise.droplet_axis = Vec2::UnitX();  // coil 0 pulls along +x
  lengthwise.coil_currents = coil(0, 1.0);
  PlantState broadside = lengthwise;
  broadside.droplet_axis = Vec2::UnitY();
  // Across the pull the lengthwise droplet is b = R0 / sqrt(2.5) wide (a threshold of 0.63x the
  // pull), the broadside one a = R0 sqrt(2.5) (1.6x): one slides, the other only creeps.
  const double slides = movedIn(rig, s, 0.3, coil(0, 1.0), lengthwise);
  EXPECT_GT(slides, 1e-4);
  EXPECT_LT(movedIn(rig, s, 0.3, coil(0, 1.0), broadside), 1e-2 * slides);
}

TEST(PlantPinning, TheFloorsDefectsVaryItWithTheirSpreadAndCorrelationLength) {
  const Rig rig = paperRig();
  PlantSettings s = quiet();
  s.pinning_static_force_n = 1e-6;
  s.pinning_sliding_force_n = 1e-6;
  s.pinning_heterogeneity = 0.2;
  s.floor_correlation_length_m = 5e-4;
  const Plant plant(rig, s, atRest(Vec2::Zero()));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> where(-0.02, 0.02);
  const double l = s.floor_correlation_length_m;
  double sum = 0.0, squares = 0.0, near = 0.0, far = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Vec2 p = drawVec2([&] { return where(rng); });
    const double f = plant.pinningForceAt(p, 0.0) / 1e-6 - 1.0;
    sum += f;
    squares += f * f;
    near += f * (plant.pinningForceAt(p + Vec2(l, 0.0), 0.0) / 1e-6 - 1.0);
    far += f * (plant.pinningForceAt(p + Vec2(0.0, 4.0 * l), 0.0) / 1e-6 - 1.0);
  }
  const double variance = squares / n - (sum / n) * (sum / n);
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(variance), 0.2, 0.03);
  // A Gaussian correlation, exp(-r² / 2 l²): 0.61 at one length, 3e-4 at four.
  EXPECT_NEAR(near / n / variance, std::exp(-0.5), 0.1);
  EXPECT_NEAR(far / n / variance, 0.0, 0.1);
  // The same seed lays the same floor; another seed another.
  const Plant again(rig, s, atRest(Vec2::Zero()));
  EXPECT_EQ(plant.pinningForceAt(Vec2(1e-3, 2e-3), 0.0), again.pinningForceAt(Vec2(1e-3, 2e-3), 0.0));
  s.seed = 2;
  const Plant other(rig, s, atRest(Vec2::Zero()));
  EXPECT_NE(plant.pinningForceAt(Vec2(1e-3, 2e-3), 0.0), other.pinningForceAt(Vec2(1e-3, 2e-3), 0.0));
}

TEST(PlantFloor, TheSlopesPushTheBallDownhillWithTheirSpread) {
  const Rig rig = paperRig();
  PlantSettings s = quiet();
  s.floor_slope_force_n = 1e-7;
  s.floor_correlation_length_m = 5e-4;
  const Plant plant(rig, s, atRest(Vec2::Zero()));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> where(-0.02, 0.02);
  double squares = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) squares += plant.floorSlopeForce(drawVec2([&] { return where(rng); })).squaredNorm();
  EXPECT_NEAR(std::sqrt(squares / (2 * n)), 1e-7, 0.1e-7);
  // Downhill on a height field: the force is a gradient, so its Jacobian is symmetric.
  const double h = 1e-7;
  for (int i = 0; i < 20; ++i) {
    const Vec2 p = drawVec2([&] { return where(rng); });
    const double dfx_dy =
        (plant.floorSlopeForce(p + Vec2(0, h)).x() - plant.floorSlopeForce(p - Vec2(0, h)).x()) / (2 * h);
    const double dfy_dx =
        (plant.floorSlopeForce(p + Vec2(h, 0)).y() - plant.floorSlopeForce(p - Vec2(h, 0)).y()) / (2 * h);
    EXPECT_NEAR(dfx_dy, dfy_dx, 1e-6 * 1e-7 / 5e-4);
  }
  EXPECT_EQ(Plant(rig, quiet(), atRest(Vec2::Zero())).floorSlopeForce(Vec2(1e-3, 0.0)), Vec2::Zero());
}

TEST(PlantFloor, ABallAtRestOnASlopeBeyondItsFrictionRollsDownhill) {
  const Rig rig = paperRig();
  PlantSettings s = quiet();
  s.floor_slope_force_n = 1e-6;
  s.ball_friction_n = 0.0;
  PlantState initial = atRest(Vec2(-0.02, 0.0));
  initial.has_ball = true;
  initial.ball_position = Vec2(0.01, 0.0);
  Plant plant(rig, s, initial);
  const Vec2 downhill = plant.floorSlopeForce(initial.ball_position);
  plant.step(Currents::Zero(), 1e-3);
  const Vec2 moved = plant.state().ball_position - initial.ball_position;
  EXPECT_GT(moved.normalized().dot(downhill.normalized()), 0.999);
  // Friction beyond the slope's push holds it.
  s.ball_friction_n = 10.0 * downhill.norm();
  Plant held(rig, s, initial);
  held.step(Currents::Zero(), 1e-3);
  EXPECT_LT((held.state().ball_position - initial.ball_position).norm(), 1e-3 * moved.norm());
}

TEST(PlantFloor, ABallOnASlopeBelowItsFrictionStaysWhereItIs) {
  // Rolling resistance is a threshold: a ball whose slope pulls at four fifths of it does not
  // creep. (A wide smooth onset let such a ball crawl 0.1 mm in 10 s, and the arrange of four
  // lost its placed objects to it.)
  const Rig rig = paperRig();
  PlantSettings s = quiet();
  s.floor_slope_force_n = 1e-7;
  PlantState initial = atRest(Vec2(-0.02, 0.0));
  initial.has_ball = true;
  initial.ball_position = Vec2(0.01, 0.0);
  s.ball_friction_n = 0.0;
  const double downhill = Plant(rig, s, initial).floorSlopeForce(initial.ball_position).norm();
  ASSERT_GT(downhill, 1e-8);
  s.ball_friction_n = downhill / 0.8;
  Plant plant(rig, s, initial);
  for (double t = 0.0; t < 10.0; t += rig.cycle_s) plant.step(Currents::Zero(), rig.cycle_s);
  EXPECT_LT((plant.state().ball_position - initial.ball_position).norm(), 1e-6);
}

TEST(PlantFloor, ThePlantsScaledDragAndOwnBallFrictionReplaceTheRigs) {
  const Rig rig = paperRig();
  PlantSettings s = reducedPlantSettings();
  PlantState start = atRest(Vec2::Zero());
  start.coil_currents = coil(0, 1.0);
  const double rig_drag = movedIn(rig, s, 1.0, coil(0, 1.0), start);
  s.drag_scale = 0.5;
  const double half_drag = movedIn(rig, s, 1.0, coil(0, 1.0), start);
  // Nearly terminal velocity: half the drag, about twice the way (more, as the pull grows).
  EXPECT_GT(half_drag / rig_drag, 1.9);

  PlantSettings b = quiet();
  b.ball_friction_n = 1e-7;
  PlantState touching = atRest(Vec2::Zero());
  touching.has_ball = true;
  touching.ball_position = Vec2(rig.droplet.footprint_radius_m + 0.5 * rig.ball.diameter_m, 0.0);
  Plant plant(rig, b, touching);
  plant.step(Currents::Zero(), 1e-5);
  const PlantState& after = plant.state();
  ASSERT_GT(after.contact_force.norm(), 5e-7);
  EXPECT_NEAR(after.ball_velocity.norm(), (after.contact_force.norm() - 1e-7) / rig.ball.drag_n_s_per_m,
              1e-5 * 1e-7 / rig.ball.drag_n_s_per_m);
}

TEST(PlantFloor, RejectsPinningAndFloorSettingsThatCannotWork) {
  const Rig rig = paperRig();
  const auto rejects = [&](const PlantSettings& s, const std::string& key) {
    try {
      Plant(rig, s, atRest(Vec2::Zero()));
      ADD_FAILURE() << "accepted bad " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  PlantSettings s = quiet();
  s.pinning_static_force_n = 1e-6;
  s.pinning_sliding_force_n = 2e-6;
  rejects(s, "pinning_sliding_force_n");
  s = quiet();
  s.pinning_static_force_n = 1e-4;
  s.pinning_release_speed_m_s = 1e-6;  // the explicit speed feedback would overshoot per sub-step
  rejects(s, "pinning_release_speed_m_s");
  s = quiet();
  s.pinning_heterogeneity = -0.1;
  rejects(s, "pinning_heterogeneity");
  s = quiet();
  s.floor_correlation_length_m = 0.0;
  rejects(s, "floor_correlation_length_m");
  s = quiet();
  s.drag_scale = 0.0;
  rejects(s, "drag_scale");
  s = quiet();
  s.ball_friction_n = -1e-9;
  rejects(s, "ball_friction_n");
  s = quiet();
  s.taper_gain = -1.0;
  rejects(s, "taper_gain");
}

}  // namespace
}  // namespace ferro
