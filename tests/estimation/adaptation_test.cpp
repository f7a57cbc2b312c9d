// Online adaptation (docs/estimation.md, "Adaptation"): a droplet whose force and drag are not
// the rig file's, moved by the filter's own model; the mobility the estimator hands the
// controllers.

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/estimation/estimator.hpp"
#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/random_draws.hpp"
#include "ferro/model/rig.hpp"
#include "support/wandering_currents.hpp"

namespace ferro::estimation {
namespace {

constexpr double kMm = 1e-3;
constexpr double kNoiseM = 0.01 * kMm;

/// A droplet of the rig's mass whose force is `force_gain` and drag `drag_gain` times the rig
/// file's, moved by wandering currents and seen with noise.
class AdaptationTest : public ::testing::Test {
 protected:
  AdaptationTest() : rig_(loadRig("paper")), map_(MonopoleFieldMap::fromRig(rig_)) {}

  struct Run {
    /// The handed gains after each cycle.
    std::vector<double> mobility;
    std::vector<double> drag;
    Vec2 final_position_error = Vec2::Zero();
  };

  Run run(Estimator& estimator, double force_gain, double drag_gain, int cycles, double peak = 0.8,
          const Vec2& ball_offset = Vec2::Constant(std::nan(""))) {
    const Actuation truth(map_, rig_.droplet.forceCoefficient() * force_gain);
    const DropletDynamics dynamics(rig_.droplet.massKg(), rig_.droplet.drag_n_s_per_m * drag_gain);
    std::normal_distribution<double> noise(0.0, kNoiseM);
    ActuationData data;
    Run out;
    for (int k = 0; k < cycles; ++k) {
      const double t = t_s_ + k * rig_.cycle_s;
      Observation o;
      o.t_s = t;
      o.lost = false;
      o.confidence = 1.0;
      o.droplet_position = droplet_.position + drawVec2([&] { return noise(rng_); });
      if (ball_offset.allFinite()) {
        o.ball_found = true;
        o.ball_position = droplet_.position + ball_offset;
      }
      estimator.correct(o);
      const Estimate& e = estimator.estimate(t);
      out.mobility.push_back(e.mobility_gain);
      out.drag.push_back(e.drag_gain);
      const Currents command = peak > 0.0 ? wandering_.next(k, droplet_.position, peak) : Currents::Zero();
      estimator.command(command, t);
      truth.evaluate(droplet_.position, command, 0, data);
      droplet_ = dynamics.step(droplet_, data.force, rig_.cycle_s);
    }
    t_s_ += cycles * rig_.cycle_s;
    out.final_position_error = estimator.estimate(t_s_).droplet_position - droplet_.position;
    return out;
  }

  Rig rig_;
  MonopoleFieldMap map_;
  DropletState droplet_;
  double t_s_ = 0.0;
  std::mt19937_64 rng_{5};
  testing::WanderingCurrents wandering_{map_, rig_.droplet.forceCoefficient(), 5};
};

/// The first cycle from which every later handed mobility lies within `fraction` of `truth`.
int settledFrom(const std::vector<double>& mobility, double truth, double fraction) {
  int from = static_cast<int>(mobility.size());
  while (from > 0 && std::abs(mobility[static_cast<std::size_t>(from - 1)] / truth - 1.0) < fraction) --from;
  return from;
}

struct Mismatch {
  double force_gain;
  double drag_gain;
  /// The rig file's drag: the paper rig's (m/k_d = 16 ms, less than a frame) or the paper
  /// profile's (4e-4 N s/m, 60 ms: three frames see the droplet take up a new speed).
  double rig_drag_n_s_per_m;
};

class FortyPercentOff : public AdaptationTest, public ::testing::WithParamInterface<Mismatch> {};

TEST_P(FortyPercentOff, TheMobilityIsLearntWithinTenSecondsAndTheDragWhereFramesResolveIt) {
  const Mismatch m = GetParam();
  rig_.droplet.drag_n_s_per_m = m.rig_drag_n_s_per_m;
  // This droplet has no unexplained force; a filter that expects the plant's (5e-7 N, wandering
  // over 1 s) takes part of the mobility's error for it for a while: ≈ 5 % low for 30 s in
  // this test, and on the simulated plant in closed loop (docs/estimation.md, "Adaptation").
  EstimatorSettings settings;
  settings.disturbance_force_n = 1e-7;
  Estimator estimator(rig_, map_, settings);
  const Run r = run(estimator, m.force_gain, m.drag_gain, 1500);
  const double truth = m.force_gain / m.drag_gain;
  const Estimator::Adaptation learnt = estimator.adaptation();
  const double tau_ms = 1e3 * rig_.droplet.massKg() / rig_.droplet.drag_n_s_per_m;
  std::printf(
      "m/k_d %.0f ms, force x%.2f, drag x%.2f: mobility x%.3f (true x%.3f, ln %.3f +- %.3f) within 10 %% from %.2f s; "
      "drag x%.3f (ln %.3f +- %.3f)\n",
      tau_ms, m.force_gain, m.drag_gain, r.mobility.back(), truth, learnt.log_mobility, learnt.log_mobility_std,
      settledFrom(r.mobility, truth, 0.10) * rig_.cycle_s, r.drag.back(), learnt.log_drag, learnt.log_drag_std);
  EXPECT_LT(settledFrom(r.mobility, truth, 0.05) * rig_.cycle_s, 10.0);
  EXPECT_NEAR(r.mobility.back() / truth, 1.0, 0.03);
  // Where frames resolve how fast the droplet takes up a new speed, its drag is learnt too.
  if (tau_ms > 30.0) {
    EXPECT_NEAR(r.drag.back() / m.drag_gain, 1.0, 0.1);
  }
  EXPECT_LT(r.final_position_error.norm(), 3.0 * kNoiseM);
}

constexpr double kPaperRigDrag = 1.5e-3;
constexpr double kPaperProfileDrag = 4e-4;
INSTANTIATE_TEST_SUITE_P(AdaptationTest, FortyPercentOff,
                         ::testing::Values(Mismatch{1.4, 1.0, kPaperRigDrag}, Mismatch{1.0, 1.4, kPaperRigDrag},
                                           Mismatch{0.6, 1.0, kPaperRigDrag}, Mismatch{1.0, 0.6, kPaperRigDrag},
                                           Mismatch{1.4, 0.6, kPaperRigDrag}, Mismatch{0.6, 1.4, kPaperRigDrag},
                                           Mismatch{1.4, 1.0, kPaperProfileDrag}, Mismatch{1.0, 1.4, kPaperProfileDrag},
                                           Mismatch{0.6, 1.0, kPaperProfileDrag}, Mismatch{1.0, 0.6, kPaperProfileDrag},
                                           Mismatch{1.4, 0.6, kPaperProfileDrag},
                                           Mismatch{0.6, 1.4, kPaperProfileDrag}));

TEST_F(AdaptationTest, ADropletThatDoesNotMoveKeepsTheNominalGains) {
  // Twice as mobile, but no currents: nothing shows it.
  Estimator estimator(rig_, map_);
  const Run r = run(estimator, 2.0, 1.0, 500, 0.0);
  for (std::size_t k = 0; k < r.mobility.size(); ++k) ASSERT_EQ(r.mobility[k], 1.0) << k;
}

TEST_F(AdaptationTest, TheHandedMobilityIsBoundedAndRateLimited) {
  EstimatorSettings settings;
  settings.adaptation.max_gain = 1.8;
  settings.adaptation.max_rate_per_s = 0.1;
  Estimator estimator(rig_, map_, settings);
  const Run r = run(estimator, 3.0, 1.0, 1500);
  double fastest = 0.0;
  for (std::size_t k = 1; k < r.mobility.size(); ++k) {
    fastest = std::max(fastest, std::abs(std::log(r.mobility[k] / r.mobility[k - 1])) / rig_.cycle_s);
  }
  EXPECT_NEAR(r.mobility.back(), 1.8, 2e-3);
  EXPECT_LE(*std::max_element(r.mobility.begin(), r.mobility.end()), 1.8 + 1e-12);
  EXPECT_LE(fastest, 0.1 + 1e-9);
  // It got there at that rate: ln 1.8 / 0.1 = 5.9 s after it was first excited.
  EXPECT_LT(settledFrom(r.mobility, 1.8, 0.01) * rig_.cycle_s, 15.0);
}

TEST_F(AdaptationTest, AnObjectTouchingTheDropletHoldsTheMobility) {
  // Learnt first; then the droplet meets more drag (what a pushed ball looks like to the filter).
  const auto afterAPush = [&](const Vec2& ball_offset) {
    droplet_ = DropletState{};
    t_s_ = 0.0;
    Estimator estimator(rig_, map_);
    const Run learnt = run(estimator, 1.0, 1.0, 750);
    const Run pushed = run(estimator, 1.0, 1.6, 750, 0.8, ball_offset);
    return pushed.mobility.back() / learnt.mobility.back();
  };
  const double touching = afterAPush(Vec2(3.5 * kMm, 0.0));
  const double apart = afterAPush(Vec2(12.0 * kMm, 0.0));
  std::printf("mobility after the extra drag: x%.3f touching, x%.3f apart\n", touching, apart);
  EXPECT_NEAR(touching, 1.0, 0.01);
  EXPECT_LT(apart, 0.8);
}

TEST_F(AdaptationTest, WithoutAdaptationTheMobilityGainIsOne) {
  EstimatorSettings settings;
  settings.adaptation.enabled = false;
  Estimator estimator(rig_, map_, settings);
  const Run r = run(estimator, 1.4, 0.6, 750);
  EXPECT_EQ(r.mobility.back(), 1.0);
  EXPECT_EQ(estimator.adaptation().log_mobility, 0.0);
  EXPECT_EQ(estimator.estimate(t_s_).coil_gains, Currents::Ones());
  EXPECT_EQ(estimator.coilGains().gains(), Currents::Ones());
}

TEST_F(AdaptationTest, RefusesSettingsThatCannotWork) {
  const auto refused = [&](auto change) {
    EstimatorSettings settings;
    change(settings.adaptation);
    EXPECT_THROW(Estimator(rig_, map_, settings), std::invalid_argument);
  };
  refused([](AdaptationSettings& a) { a.prior_std = 0.0; });
  refused([](AdaptationSettings& a) { a.mobility_excited_std = -1.0; });
  refused([](AdaptationSettings& a) { a.drag_excited_std = 0.0; });
  refused([](AdaptationSettings& a) { a.drag_random_walk_per_sqrt_s = -1.0; });
  refused([](AdaptationSettings& a) { a.min_gain = 1.2; });
  refused([](AdaptationSettings& a) { a.max_gain = 0.9; });
  refused([](AdaptationSettings& a) { a.max_rate_per_s = -0.1; });
  refused([](AdaptationSettings& a) { a.mobility_random_walk_per_sqrt_s = -1.0; });
}

}  // namespace
}  // namespace ferro::estimation
