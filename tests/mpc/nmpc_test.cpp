// The NMPC controller: hard bounds, graceful saturation, closed-loop accuracy on the nominal
// model, the fallback path, delay compensation, and Ipopt's own derivative checker.

#include <algorithm>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/mpc/latency_predictor.hpp"
#include "ferro/mpc/nmpc.hpp"
#include "ferro/mpc/pid_baseline.hpp"
#include "../../mpc/src/realtime_shooting.hpp"

namespace ferro::mpc {
namespace {

/// The controllers' own model as a plant: exact drag step, point force, the long axis turning
/// towards ±B with the model's time constant, no noise.
class NominalPlant {
 public:
  NominalPlant(const Rig& rig, const FieldMap& map, const Vec2& start)
      : actuation_(map, rig.droplet.forceCoefficient()),
        dynamics_(rig.droplet.massKg(), rig.droplet.drag_n_s_per_m),
        state_{start, Vec2::Zero()} {}
  void step(const Currents& currents, double dt) {
    actuation_.evaluate(state_.position, currents, 0, data_);
    state_ = dynamics_.step(state_, data_.force, dt);
    if (data_.b.norm() > 1e-4) {
      const double turned = 1.0 - std::exp(-dt / NmpcSettings().axis_time_constant_s);
      axis_angle_rad_ += turned * axialAngleDifference(std::atan2(data_.b.y(), data_.b.x()), axis_angle_rad_);
    }
  }
  Estimate estimate(double t) const {
    Estimate e;
    e.t_s = t;
    e.droplet_position = state_.position;
    e.droplet_velocity = state_.velocity;
    e.droplet_axis = Vec2(std::cos(axis_angle_rad_), std::sin(axis_angle_rad_));
    return e;
  }
  const DropletState& state() const { return state_; }
  double axisAngle() const { return axis_angle_rad_; }

 private:
  double axis_angle_rad_ = 0.0;
  Actuation actuation_;
  DropletDynamics dynamics_;
  DropletState state_;
  ActuationData data_;
};

struct LoopResult {
  double max_error_m = 0.0;
  double rms_error_m = 0.0;
  double max_current_a = 0.0;
  int fallbacks = 0;
};

/// Closes the loop on the nominal plant for `cycles`, errors counted after `settle` cycles.
LoopResult runLoop(control::Controller& controller, const Rig& rig, const FieldMap& map, const control::Path& path,
                   int cycles, int settle) {
  NominalPlant plant(rig, map, path.sample(0.0).position);
  LoopResult r;
  double sum = 0.0;
  for (int k = 0; k < cycles; ++k) {
    const double t = k * rig.cycle_s;
    const control::Command& c = controller.step(plant.estimate(t), t);
    r.max_current_a = std::max(r.max_current_a, c.currents.cwiseAbs().maxCoeff());
    r.fallbacks += c.fallback ? 1 : 0;
    plant.step(c.currents, rig.cycle_s);
    if (k >= settle) {
      const double e = (plant.state().position - path.sample(t + rig.cycle_s).position).norm();
      r.max_error_m = std::max(r.max_error_m, e);
      sum += e * e;
    }
  }
  r.rms_error_m = std::sqrt(sum / std::max(1, cycles - settle));
  return r;
}

class NmpcTest : public ::testing::Test {
 protected:
  std::shared_ptr<const control::Path> circle(double omega) {
    return std::shared_ptr<const control::Path>(control::makeCircle(Vec2::Zero(), 0.0132, omega, 0.0, 0.0));
  }
  /// These tests check what the controller does, not how fast: with the cycle's budget they
  /// would depend on the machine's load. Time-outs are forced through the testing hooks.
  static NmpcSettings untimedSettings() {
    NmpcSettings s;
    s.time_budget_s = 10.0;
    return s;
  }
  /// `count` identical controllers on the 0.2 rad/s circle, after the same ten cycles on the
  /// same plant (the last one's currents applied); the estimate at 0.2 s, after them.
  Estimate identicalPasts(std::vector<std::unique_ptr<Nmpc>>& runs, int count) {
    const auto path = circle(0.2);
    for (int r = 0; r < count; ++r) {
      runs.push_back(std::make_unique<Nmpc>(rig, map, control::Reference(path, control::DeformationSpec{}), untimed));
    }
    NominalPlant plant(rig, map, path->sample(0.0).position);
    for (int k = 0; k < 10; ++k) {
      const double t = k * rig.cycle_s;
      const Estimate e = plant.estimate(t);
      Currents applied = Currents::Zero();
      for (auto& run : runs) applied = run->step(e, t).currents;
      plant.step(applied, rig.cycle_s);
    }
    return plant.estimate(0.2);
  }
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const NmpcSettings untimed = untimedSettings();
};

TEST_F(NmpcTest, TracksThePaperCircleOnItsOwnModelAlmostExactly) {
  const auto path = circle(0.2);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  const LoopResult r = runLoop(nmpc, rig, map, *path, 150, 25);
  EXPECT_LT(r.rms_error_m, 5e-6);
  EXPECT_EQ(r.fallbacks, 0);
}

TEST_F(NmpcTest, ACoilTakenOutGetsNoCurrentAndTheCircleIsStillTracked) {
  // The rig loop tells the controller a coil is dead: its current moves nothing in the model
  // from then on, so the power cost drives it to zero and the other four do the work.
  const auto path = circle(0.2);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  NominalPlant plant(rig, map, path->sample(0.0).position);
  double coil_2_before = 0.0;
  double coil_2_after = 0.0;
  double worst_error_m = 0.0;
  for (int k = 0; k < 120; ++k) {
    const double t = k * rig.cycle_s;
    if (k == 40) nmpc.takeOutCoil(2);
    const control::Command& c = nmpc.step(plant.estimate(t), t);
    // The plan it starts from still uses the coil and the current-rate cost lets it go
    // gradually: a few cycles take it out.
    if (k < 40) coil_2_before = std::max(coil_2_before, std::abs(c.currents[2]));
    if (k >= 60) coil_2_after = std::max(coil_2_after, std::abs(c.currents[2]));
    Currents applied = c.currents;
    applied[2] = 0.0;  // the winding is open
    plant.step(applied, rig.cycle_s);
    if (k > 60)
      worst_error_m = std::max(worst_error_m, (plant.state().position - path->sample(t + rig.cycle_s).position).norm());
  }
  EXPECT_GT(coil_2_before, 0.05);
  EXPECT_LT(coil_2_after, 1e-3);
  EXPECT_LT(worst_error_m, 0.2e-3);
}

TEST_F(NmpcTest, TracksTheAxisInTangentialModeToo) {
  const auto path = circle(0.2);
  control::DeformationSpec spec;
  spec.mode = control::DeformationMode::kTangential;
  spec.sigma = 2.0;
  const control::Reference reference(path, spec);
  Nmpc nmpc(rig, map, reference, untimed);
  NominalPlant plant(rig, map, path->sample(0.0).position);
  double worst_angle = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double t = k * rig.cycle_s;
    const control::Command& c = nmpc.step(plant.estimate(t), t);
    FieldJet jet;
    map.evaluate(plant.state().position, 0, jet);
    const Vec2 b = jet.b * c.currents;
    plant.step(c.currents, rig.cycle_s);
    // The droplet's axis, which turns 40 ms behind the field, against the reference's.
    const Vec2 axis = reference.sample(t + rig.cycle_s).axis;
    if (k > 10) {
      worst_angle =
          std::max(worst_angle, std::abs(axialAngleDifference(plant.axisAngle(), std::atan2(axis.y(), axis.x()))));
      EXPECT_NEAR(b.norm(), DeformationLaw(rig.deformation).fieldForSigma(2.0), 0.3e-3);
    }
  }
  EXPECT_LT(worst_angle, 3.0 * M_PI / 180.0);
}

/// What a deformation run on the nominal plant gives: the droplet's worst axis error and its
/// field's magnitude range after the first half second, and the position rms.
struct DeformationRun {
  double worst_axis_deg = 0.0;
  double least_field_t = 1e9, most_field_t = 0.0;
  double rms_error_m = 0.0;
};

DeformationRun runDeformation(const Rig& rig, const FieldMap& map, const control::Reference& reference,
                              const NmpcSettings& settings, int cycles) {
  Nmpc nmpc(rig, map, reference, settings);
  NominalPlant plant(rig, map, reference.path().sample(0.0).position);
  DeformationRun r;
  double sum = 0.0;
  int counted = 0;
  for (int k = 0; k < cycles; ++k) {
    const double t = k * rig.cycle_s;
    const control::Command& c = nmpc.step(plant.estimate(t), t);
    FieldJet jet;
    map.evaluate(plant.state().position, 0, jet);
    const double field = (jet.b * c.currents).norm();
    plant.step(c.currents, rig.cycle_s);
    if (k < 25) continue;
    const Vec2 axis = reference.sample(t + rig.cycle_s).axis;
    r.worst_axis_deg =
        std::max(r.worst_axis_deg,
                 std::abs(axialAngleDifference(plant.axisAngle(), std::atan2(axis.y(), axis.x()))) * 180.0 / M_PI);
    r.least_field_t = std::min(r.least_field_t, field);
    r.most_field_t = std::max(r.most_field_t, field);
    sum += (plant.state().position - reference.path().sample(t + rig.cycle_s).position).squaredNorm();
    ++counted;
  }
  r.rms_error_m = std::sqrt(sum / counted);
  return r;
}

TEST_F(NmpcTest, TheAxisToleranceHoldsWhereTheWeightAloneTradesTheAxisForPosition) {
  // A fast radial circle with a weak axis weight: left to the weight, the plan turns the field
  // off the axis to pull; the tolerance is a bound, and it holds.
  control::DeformationSpec spec;
  spec.mode = control::DeformationMode::kRadial;
  spec.sigma = 2.0;
  NmpcSettings weak = untimed;
  weak.weights.axis = 1.0;
  spec.tolerance_rad = 40.0 * M_PI / 180.0;
  const DeformationRun loose = runDeformation(rig, map, control::Reference(circle(0.8), spec), weak, 150);
  spec.tolerance_rad = 3.0 * M_PI / 180.0;
  const DeformationRun held = runDeformation(rig, map, control::Reference(circle(0.8), spec), weak, 150);
  EXPECT_GT(loose.worst_axis_deg, 10.0);
  // The plan's field within 3°; the lagging axis a little beyond in the turns.
  EXPECT_LT(held.worst_axis_deg, 3.75);
  // What the bound costs: the position the axis was traded for.
  EXPECT_GT(held.rms_error_m, loose.rms_error_m);
}

TEST_F(NmpcTest, AFieldAheadOfTheWantedAxisByItsTimeConstantHoldsALaggingAxisOnIt) {
  // The nominal plant's axis turns 40 ms behind the field: at 0.8 rad/s tangential that is a
  // 1.8° lag, which the field aimed 40 ms ahead removes. (A 1° tolerance keeps the field on
  // its aim.)
  control::DeformationSpec spec;
  spec.mode = control::DeformationMode::kTangential;
  spec.sigma = 2.0;
  spec.tolerance_rad = 1.0 * M_PI / 180.0;
  NmpcSettings ahead = untimed;
  NmpcSettings at_once = untimed;
  at_once.axis_time_constant_s = 0.0;
  const DeformationRun lagging = runDeformation(rig, map, control::Reference(circle(0.8), spec), at_once, 150);
  const DeformationRun led = runDeformation(rig, map, control::Reference(circle(0.8), spec), ahead, 150);
  EXPECT_GT(lagging.worst_axis_deg, 1.5);
  EXPECT_LT(led.worst_axis_deg, 0.5 * lagging.worst_axis_deg);
}

TEST_F(NmpcTest, TheSigmaToleranceKeepsTheFieldInItsBand) {
  // With almost no weight on the field's magnitude, only the band holds |B| near the wanted σ.
  control::DeformationSpec spec;
  spec.mode = control::DeformationMode::kRadial;
  spec.sigma = 2.0;
  NmpcSettings weak = untimed;
  weak.weights.field_magnitude_per_mt2 = 1e-3;
  const DeformationRun free = runDeformation(rig, map, control::Reference(circle(0.8), spec), weak, 150);
  spec.sigma_tolerance = 0.1;
  const DeformationRun banded = runDeformation(rig, map, control::Reference(circle(0.8), spec), weak, 150);
  const DeformationLaw law(rig.deformation);
  EXPECT_TRUE(free.least_field_t < law.fieldForSigma(1.9) || free.most_field_t > law.fieldForSigma(2.1));
  EXPECT_GE(banded.least_field_t, law.fieldForSigma(1.9) * 0.99);
  EXPECT_LE(banded.most_field_t, law.fieldForSigma(2.1) * 1.01);
}

TEST_F(NmpcTest, ReferenceBeyondTheCurrentLimitIsMetWithinBoundsAndBetterThanClippedPid) {
  // 2 rad/s on the 26.4 mm circle is 26 mm/s: more than the coils can drive.
  const auto path = circle(2.0);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  const LoopResult n = runLoop(nmpc, rig, map, *path, 200, 50);
  EXPECT_LE(n.max_current_a, rig.coils.max_current_a);         // hard bounds, never clipped afterwards
  EXPECT_GT(n.max_current_a, 0.99 * rig.coils.max_current_a);  // it does use the full range

  PidTuning clip;
  clip.saturation = SaturationPolicy::kClip;
  PidBaseline pid(rig, map, control::Reference(path, control::DeformationSpec{}), paperPidSettings(rig, clip));
  const LoopResult p = runLoop(pid, rig, map, *path, 200, 50);
  EXPECT_LE(p.max_current_a, rig.coils.max_current_a);
  EXPECT_LT(n.rms_error_m, 0.5 * p.rms_error_m);
}

TEST_F(NmpcTest, AFailedSolveFallsBackToThePreviousPlan) {
  const auto path = circle(0.2);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  NominalPlant plant(rig, map, path->sample(0.0).position);
  for (int k = 0; k < 10; ++k) {
    const control::Command& c = nmpc.step(plant.estimate(k * rig.cycle_s), k * rig.cycle_s);
    plant.step(c.currents, rig.cycle_s);
  }
  // The plan made at cycle 9 holds its second interval's control for cycle 10.
  const std::vector<Vec2> predicted_before = nmpc.step(plant.estimate(0.18), 0.18).predicted;
  (void)predicted_before;
  nmpc.failNextSolve();
  const control::Command& failed = nmpc.step(plant.estimate(0.2), 0.2);
  EXPECT_EQ(failed.status, control::SolveStatus::kFailed);
  EXPECT_TRUE(failed.fallback);
  EXPECT_GT(failed.currents.norm(), 0.0);
  EXPECT_LE(failed.currents.cwiseAbs().maxCoeff(), rig.coils.max_current_a);
  EXPECT_EQ(nmpc.fallbacks(), 1);

  nmpc.timeOutNextSolve();
  const control::Command& late = nmpc.step(plant.estimate(0.22), 0.22);
  EXPECT_EQ(late.status, control::SolveStatus::kTimeout);
  EXPECT_TRUE(late.fallback);
  EXPECT_EQ(nmpc.fallbacks(), 2);

  // And it recovers on the next cycle.
  const control::Command& next = nmpc.step(plant.estimate(0.24), 0.24);
  EXPECT_FALSE(next.fallback);
  EXPECT_TRUE(next.status == control::SolveStatus::kOk || next.status == control::SolveStatus::kSaturated);
}

TEST_F(NmpcTest, AnIterateReachedBeforeTheDeadlineIsUsedWhenItIsConsistent) {
  // Three identical controllers see the same past; the next cycle differs only in how the
  // solve ends: converged (9 iterations), stopped after 7 (its iterate is consistent by then),
  // stopped at its start.
  std::vector<std::unique_ptr<Nmpc>> runs;
  // A knock the old plan did not foresee, so that the solve has to move away from its start.
  Estimate knocked = identicalPasts(runs, 3);
  knocked.droplet_position += Vec2(0.3e-3, -0.2e-3);

  const Currents converged = runs[0]->step(knocked, 0.2).currents;
  runs[1]->timeOutNextSolveAtIteration(7);
  const control::Command partial = runs[1]->step(knocked, 0.2);
  runs[2]->timeOutNextSolveAtIteration(0);
  const control::Command stale = runs[2]->step(knocked, 0.2);

  EXPECT_EQ(partial.status, control::SolveStatus::kPartial);
  EXPECT_FALSE(partial.fallback);
  EXPECT_EQ(partial.iterations, 7);
  EXPECT_EQ(runs[1]->fallbacks(), 0);
  EXPECT_LE(partial.currents.cwiseAbs().maxCoeff(), rig.coils.max_current_a);
  // Stopped at the start itself there is nothing new: the previous plan is used.
  EXPECT_EQ(stale.status, control::SolveStatus::kTimeout);
  EXPECT_TRUE(stale.fallback);
  // Most of a solve from this cycle's state beats the plan made for the old state.
  EXPECT_LT((partial.currents - converged).norm(), 0.5 * (stale.currents - converged).norm());
}

TEST(IterateUseTest, OnlyAConvergedSolveIsUsedWithoutBeatingItsStart) {
  EXPECT_EQ(iterateUse(true, false, true, false), IterateUse::kSolution);
  // Cut short by the budget, consistent: used as it is only when its rollout beats the start.
  EXPECT_EQ(iterateUse(false, true, true, true), IterateUse::kPartial);
  EXPECT_EQ(iterateUse(false, true, true, false), IterateUse::kFallback);
  // Not consistent yet, or failed: its rollout, when that beats the start.
  EXPECT_EQ(iterateUse(false, true, false, true), IterateUse::kRolledOut);
  EXPECT_EQ(iterateUse(false, false, false, true), IterateUse::kRolledOut);
  EXPECT_EQ(iterateUse(false, false, false, false), IterateUse::kFallback);
}

TEST_F(NmpcTest, AnInconsistentIterateIsRolledOutAndUsedWhenItBeatsTheOldPlan) {
  // As above, but a larger knock and a stop after the first iteration: that iterate's states do
  // not yet match its controls, and its controls, rolled out, are still a better plan than the
  // old one shifted.
  std::vector<std::unique_ptr<Nmpc>> runs;
  Estimate knocked = identicalPasts(runs, 2);
  knocked.droplet_position += Vec2(1.5e-3, -1.0e-3);
  knocked.droplet_velocity += Vec2(-5e-3, 5e-3);

  const Currents converged = runs[0]->step(knocked, 0.2).currents;
  runs[1]->timeOutNextSolveAtIteration(1);
  const control::Command rolled_out = runs[1]->step(knocked, 0.2);
  EXPECT_EQ(rolled_out.status, control::SolveStatus::kPartial);
  EXPECT_FALSE(rolled_out.fallback);
  EXPECT_EQ(rolled_out.iterations, 1);
  EXPECT_EQ(runs[1]->fallbacks(), 0);
  EXPECT_LE(rolled_out.currents.cwiseAbs().maxCoeff(), rig.coils.max_current_a);
  EXPECT_FALSE(rolled_out.currents.isApprox(converged, 1e-3));
  // The next cycle starts from the rolled-out plan and converges again.
  const control::Command next = runs[1]->step(knocked, 0.22);
  EXPECT_TRUE(next.status == control::SolveStatus::kOk || next.status == control::SolveStatus::kSaturated);
}

TEST_F(NmpcTest, RecoversAfterItsPlanHasRunOut) {
  const auto path = circle(0.4);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  NominalPlant plant(rig, map, path->sample(0.0).position);
  int zero_commands = 0;
  double final_error = 0.0;
  for (int k = 0; k < 150; ++k) {
    const double t = k * rig.cycle_s;
    // 40 failed cycles (0.8 s) outlast the 0.54 s plan: zero currents, the droplet drifts off.
    if (k >= 10 && k < 50) nmpc.failNextSolve();
    const control::Command& c = nmpc.step(plant.estimate(t), t);
    zero_commands += c.currents == Currents::Zero() ? 1 : 0;
    plant.step(c.currents, rig.cycle_s);
    final_error = (plant.state().position - path->sample(t + rig.cycle_s).position).norm();
  }
  EXPECT_GT(zero_commands, 5);
  EXPECT_LT(final_error, 2e-5);
}

TEST_F(NmpcTest, WithoutAnyPlanAFailedSolveCommandsZeroCurrents) {
  const auto path = circle(0.2);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  nmpc.failNextSolve();
  Estimate e;
  e.droplet_position = path->sample(0.0).position;
  const control::Command& c = nmpc.step(e, 0.0);
  EXPECT_EQ(c.status, control::SolveStatus::kFailed);
  EXPECT_FALSE(c.fallback);
  EXPECT_EQ(c.currents, Currents::Zero());
}

TEST_F(NmpcTest, ALostOrNonFiniteEstimateGivesASafeStop) {
  const auto path = circle(0.2);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  Estimate e;
  e.droplet_position = path->sample(0.0).position;
  nmpc.step(e, 0.0);
  e.lost = true;
  EXPECT_EQ(nmpc.step(e, 0.02).status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(nmpc.step(e, 0.02).currents, Currents::Zero());
  e.lost = false;
  e.droplet_velocity = Vec2(std::nan(""), 0.0);
  EXPECT_EQ(nmpc.step(e, 0.04).status, control::SolveStatus::kSafeStop);
}

TEST_F(NmpcTest, ADropletRunningFarFasterThanItsReferenceIsBrakedWithZeroCurrents) {
  // The paper's circle asks for 2.6 mm/s: braked beyond 10 + 2 x 2.6 mm/s (NmpcSettings).
  const auto path = circle(0.2);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  Estimate e;
  e.droplet_position = path->sample(0.0).position;
  ASSERT_NE(nmpc.step(e, 0.0).status, control::SolveStatus::kBraking);
  // Where the cycle's currents take effect (a cycle on, m / k_d = 24 ms on this rig) still
  // ≈ 26 mm/s.
  e.droplet_velocity = Vec2(60e-3, 0.0);
  const control::Command& braked = nmpc.step(e, 0.02);
  EXPECT_EQ(braked.status, control::SolveStatus::kBraking);
  EXPECT_EQ(braked.currents, Currents::Zero());
  EXPECT_FALSE(braked.fallback);
  EXPECT_STREQ(toString(braked.status), "braking");
  // Slowed down, it is planned for again.
  e.droplet_velocity = Vec2(2e-3, 0.0);
  const control::Command& again = nmpc.step(e, 0.04);
  EXPECT_NE(again.status, control::SolveStatus::kBraking);
  EXPECT_GT(again.currents.cwiseAbs().maxCoeff(), 0.0);
  // A droplet as fast as its reference asks (the 1.6 rad/s circle: 21 mm/s) is not braked.
  const auto fast = circle(1.6);
  Nmpc fast_nmpc(rig, map, control::Reference(fast, control::DeformationSpec{}), untimed);
  Estimate on_fast;
  on_fast.droplet_position = fast->sample(0.0).position;
  on_fast.droplet_velocity = fast->sample(0.0).velocity;
  ASSERT_GT(on_fast.droplet_velocity.norm(), 20e-3);
  EXPECT_NE(fast_nmpc.step(on_fast, 0.0).status, control::SolveStatus::kBraking);
}

TEST_F(NmpcTest, LatencyPredictorReplaysTheCommandsSent) {
  LatencyPredictor predictor(rig, map);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  const DropletDynamics dynamics(rig.droplet.massKg(), rig.droplet.drag_n_s_per_m);
  Currents a, b;
  a << 1.0, -0.5, 0.2, 0.0, 0.3;
  b << -0.2, 1.5, 0.0, -1.0, 0.4;
  predictor.recordCommand(0.00, a);
  predictor.recordCommand(0.02, b);
  Estimate e;
  e.t_s = 0.0;
  e.droplet_position = Vec2(0.004, -0.003);
  e.droplet_velocity = Vec2(0.001, 0.0);
  DropletState x{e.droplet_position, e.droplet_velocity};
  ActuationData d;
  actuation.evaluate(x.position, a, 0, d);
  x = dynamics.step(x, d.force, 0.02);
  actuation.evaluate(x.position, b, 0, d);
  x = dynamics.step(x, d.force, 0.02);
  const DropletState predicted = predictor.predict(e, 0.04);
  EXPECT_LT((predicted.position - x.position).norm(), 1e-15);
  EXPECT_LT((predicted.velocity - x.velocity).norm(), 1e-13);
}

TEST_F(NmpcTest, OneCycleOfLatencyIsCompensated) {
  const auto path = circle(0.4);
  Nmpc nmpc(rig, map, control::Reference(path, control::DeformationSpec{}), untimed);
  NominalPlant plant(rig, map, path->sample(0.0).position);
  Estimate delayed = plant.estimate(0.0);
  double worst = 0.0;
  for (int k = 0; k < 150; ++k) {
    const double t = k * rig.cycle_s;
    const control::Command& c = nmpc.step(delayed, t);  // the frame is one cycle old
    delayed = plant.estimate(t);
    plant.step(c.currents, rig.cycle_s);
    if (k > 25) worst = std::max(worst, (plant.state().position - path->sample(t + rig.cycle_s).position).norm());
  }
  EXPECT_LT(worst, 2e-5);
}

TEST_F(NmpcTest, IpoptsDerivativeCheckerFindsNoErrors) {
  const auto path = circle(0.2);
  control::DeformationSpec spec;
  spec.mode = control::DeformationMode::kRadial;
  spec.sigma = 2.0;
  NmpcSettings settings;
  settings.steps_s = {0.02, 0.04, 0.06};
  settings.derivative_check = true;
  settings.cold_time_budget_s = 10.0;
  Nmpc nmpc(rig, map, control::Reference(path, spec), settings);
  Estimate e;
  e.droplet_position = path->sample(0.0).position + Vec2(2e-4, -1e-4);
  e.droplet_velocity = Vec2(1e-3, 2e-3);
  ::testing::internal::CaptureStdout();
  nmpc.step(e, 0.0);
  const std::string report = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(report.find("No errors detected by derivative checker"), std::string::npos) << report.substr(0, 4000);
}

}  // namespace
}  // namespace ferro::mpc
