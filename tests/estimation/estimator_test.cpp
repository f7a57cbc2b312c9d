// The Kalman filter: consistency on the plant (normalised innovations), the latency
// prediction, the disturbance estimate, losing and restarting a track.

#include "ferro/estimation/estimator.hpp"

#include <cmath>
#include <stdexcept>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/rig.hpp"
#include "support/allocation_counter.hpp"
#include "support/wandering_currents.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro::estimation {
namespace {

constexpr double kMm = 1e-3;

class EstimatorTest : public ::testing::Test {
 protected:
  EstimatorTest() : rig_(loadRig("paper")), map_(MonopoleFieldMap::fromRig(rig_)) {}

  Currents wander(int cycle, const Vec2& position, double peak = 0.8) { return wandering_.next(cycle, position, peak); }

  Observation seen(const PlantState& s, double noise_m) {
    std::normal_distribution<double> noise(0.0, noise_m);
    Observation o;
    o.t_s = s.t_s;
    o.lost = false;
    o.confidence = 1.0;
    o.droplet_position = s.droplet_position + drawVec2([&] { return noise(rng_); });
    o.droplet_sigma = s.droplet_sigma;
    o.droplet_axis = s.droplet_axis;
    return o;
  }

  Rig rig_;
  MonopoleFieldMap map_;
  std::mt19937_64 rng_{11};
  testing::WanderingCurrents wandering_{map_, rig_.droplet.forceCoefficient(), 11};
};

TEST_F(EstimatorTest, InnovationsOnThePlantAreConsistentWithTheirCovariance) {
  // The full plant, with every effect the filter does not model, and its wandering disturbance.
  Plant plant(rig_, PlantSettings{}, PlantState{});
  EstimatorSettings settings;
  settings.position_noise_m = 0.02 * kMm;
  Estimator estimator(rig_, map_, settings);
  std::vector<double> nis;
  const int cycles = 1500;
  for (int k = 0; k < cycles; ++k) {
    const double t = k * rig_.cycle_s;
    estimator.correct(seen(plant.state(), settings.position_noise_m));
    if (k >= 50) nis.push_back(estimator.lastNis());
    const Currents command = wander(k, plant.state().droplet_position);
    estimator.command(command, t);
    plant.step(command, rig_.cycle_s);
  }
  double mean = 0.0;
  int beyond_95 = 0;
  for (double v : nis) {
    mean += v / static_cast<double>(nis.size());
    beyond_95 += v > 5.991;  // chi-square, 2 degrees of freedom, 95 %
  }
  const double n = static_cast<double>(nis.size());
  // The mean of n chi-square(2) variables has mean 2 and standard deviation 2 / sqrt(n); the
  // bounds are its 99.9 % interval.
  std::printf("mean NIS %.3f over %zu cycles, %.1f %% beyond the 95 %% bound\n", mean, nis.size(),
              100.0 * beyond_95 / n);
  EXPECT_GT(mean, 2.0 - 3.3 * 2.0 / std::sqrt(n));
  EXPECT_LT(mean, 2.0 + 3.3 * 2.0 / std::sqrt(n));
  EXPECT_LT(beyond_95 / n, 0.08);
}

TEST_F(EstimatorTest, PredictingOverTheLatencyBeatsUsingTheFrameAsItIs) {
  Plant plant(rig_, PlantSettings{}, PlantState{});
  Estimator estimator(rig_, map_);
  const int latency = 3;
  std::vector<Observation> frames;
  double delayed_sq = 0.0, predicted_sq = 0.0, reach = 0.0;
  int count = 0;
  for (int k = 0; k < 600; ++k) {
    const double t = k * rig_.cycle_s;
    frames.push_back(seen(plant.state(), 0.01 * kMm));
    if (k >= latency) {
      // The frame of cycle k - latency arrives now; the currents computed now act from t on.
      estimator.correct(frames[static_cast<std::size_t>(k - latency)]);
      const Vec2 as_seen = estimator.estimate(frames[static_cast<std::size_t>(k - latency)].t_s).droplet_position;
      const Vec2 predicted = estimator.estimate(t).droplet_position;
      if (k >= 100) {
        delayed_sq += (as_seen - plant.state().droplet_position).squaredNorm();
        predicted_sq += (predicted - plant.state().droplet_position).squaredNorm();
        ++count;
      }
    }
    const Currents command = wander(k, plant.state().droplet_position, 1.5);
    estimator.command(command, t);
    plant.step(command, rig_.cycle_s);
    reach = std::max(reach, plant.state().droplet_position.norm());
  }
  EXPECT_LT(reach, 20 * kMm);
  const double delayed_rms = std::sqrt(delayed_sq / count);
  const double predicted_rms = std::sqrt(predicted_sq / count);
  std::printf("position error at the time the currents act: %.4f mm as seen, %.4f mm predicted\n", delayed_rms / kMm,
              predicted_rms / kMm);
  EXPECT_LT(predicted_rms, 0.3 * delayed_rms);
}

TEST_F(EstimatorTest, LearnsAConstantForceTheModelDoesNotHave) {
  // The filter's own model plus a steady push of 1.2e-6 N, more than twice the plant's typical
  // wander. The filter expects the disturbance to decay over its correlation time, so it
  // learns a steady one only to within ≈ 15 %; the droplet's motion is still predicted right.
  // Without adaptation: with it, part of a push along the motion is taken for less mobility.
  const Vec2 push(1e-6, -0.6e-6);
  const Actuation actuation(map_, rig_.droplet.forceCoefficient());
  const DropletDynamics dynamics(rig_.droplet.massKg(), rig_.droplet.drag_n_s_per_m);
  EstimatorSettings settings;
  settings.adaptation.enabled = false;
  Estimator estimator(rig_, map_, settings);
  DropletState truth;
  ActuationData data;
  for (int k = 0; k < 400; ++k) {
    const double t = k * rig_.cycle_s;
    PlantState s;
    s.t_s = t;
    s.droplet_position = truth.position;
    estimator.correct(seen(s, 0.01 * kMm));
    const Currents command = wander(k, truth.position, 0.4);
    estimator.command(command, t);
    actuation.evaluate(truth.position, command, 0, data);
    truth = dynamics.step(truth, data.force + push, rig_.cycle_s);
  }
  const Estimate& e = estimator.estimate(400 * rig_.cycle_s);
  EXPECT_LT((e.disturbance_force - push).norm(), 0.2 * push.norm()) << e.disturbance_force.transpose();
  EXPECT_LT((e.droplet_position - truth.position).norm(), 0.02 * kMm);
}

TEST_F(EstimatorTest, LearnsTheCoilGainsOfAPlantWithACalibrationErrorAndHandsThemOn) {
  // The full plant, its coils 10 % off at random; its droplet's axis lags the true field.
  PlantSettings plant_settings;
  plant_settings.calibration_error = 0.1;
  plant_settings.seed = 4;
  Plant plant(rig_, plant_settings, PlantState{});
  const Currents true_logs = Plant::calibrationGains(plant_settings).array().log();
  const Currents true_differential = true_logs.array() - true_logs.mean();
  Estimator estimator(rig_, map_);
  for (int k = 0; k < 1500; ++k) {
    const double t = k * rig_.cycle_s;
    estimator.correct(seen(plant.state(), 0.01 * kMm));
    const Currents command = wander(k, plant.state().droplet_position, 1.5);
    estimator.command(command, t);
    plant.step(command, rig_.cycle_s);
  }
  const Currents handed = estimator.estimate(1500 * rig_.cycle_s).coil_gains.array().log();
  const Currents learnt = estimator.coilGains().gains().array().log();
  std::printf("coil gains, ln less their mean: true %s, learnt %s, handed %s\n",
              ::testing::PrintToString(true_differential.transpose()).c_str(),
              ::testing::PrintToString((learnt.array() - learnt.mean()).transpose()).c_str(),
              ::testing::PrintToString(handed.transpose()).c_str());
  EXPECT_LT((learnt.array() - learnt.mean() - true_differential.array()).abs().maxCoeff(), 0.02);
  EXPECT_LT((handed - learnt).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(EstimatorTest, FlagsLostAfterTheSetFramesAndRestartsWhereTheDropletReappears) {
  EstimatorSettings settings;
  settings.lost_after_frames = 3;
  Estimator estimator(rig_, map_, settings);
  EXPECT_TRUE(estimator.estimate(0.0).lost);  // nothing seen yet
  PlantState s;
  s.droplet_position = Vec2(1e-3, 2e-3);
  estimator.correct(seen(s, 1e-6));
  EXPECT_FALSE(estimator.estimate(0.0).lost);
  Observation missing;
  for (int k = 1; k <= 3; ++k) {
    missing.t_s = k * rig_.cycle_s;
    estimator.correct(missing);
    EXPECT_EQ(estimator.estimate(missing.t_s).lost, k >= 3) << k;
  }
  s.t_s = 4 * rig_.cycle_s;
  s.droplet_position = Vec2(-10e-3, 5e-3);
  estimator.correct(seen(s, 1e-6));
  const Estimate& e = estimator.estimate(s.t_s);
  EXPECT_FALSE(e.lost);
  EXPECT_LT((e.droplet_position - s.droplet_position).norm(), 1e-5);
  EXPECT_LT(e.droplet_velocity.norm(), 1e-9);
}

TEST_F(EstimatorTest, FollowsTheBallAndItsSpeed) {
  Estimator estimator(rig_, map_);
  const Vec2 speed(2e-3, -1e-3);
  for (int k = 0; k < 100; ++k) {
    Observation o;
    o.t_s = k * rig_.cycle_s;
    o.lost = false;
    o.confidence = 1.0;
    o.ball_found = true;
    o.ball_position = Vec2(1e-3, 0.0) + o.t_s * speed;
    estimator.correct(o);
  }
  const Estimate& e = estimator.estimate(100 * rig_.cycle_s);
  EXPECT_TRUE(e.has_ball);
  EXPECT_LT((e.ball_velocity - speed).norm(), 0.05 * speed.norm());
  EXPECT_LT((e.ball_position - (Vec2(1e-3, 0.0) + 100 * rig_.cycle_s * speed)).norm(), 5e-6);
}

TEST_F(EstimatorTest, RejectsTimeRunningBackwards) {
  Estimator estimator(rig_, map_);
  PlantState s;
  s.t_s = 1.0;
  estimator.correct(seen(s, 1e-6));
  s.t_s = 0.5;
  EXPECT_THROW(estimator.correct(seen(s, 1e-6)), std::invalid_argument);
  EXPECT_THROW(estimator.estimate(0.9), std::invalid_argument);
  estimator.command(Currents::Zero(), 1.0);
  EXPECT_THROW(estimator.command(Currents::Zero(), 0.9), std::invalid_argument);
  EstimatorSettings bad;
  bad.position_noise_m = 0.0;
  EXPECT_THROW(Estimator(rig_, map_, bad), std::invalid_argument);
}

TEST_F(EstimatorTest, TheCycleDoesNotAllocate) {
  Plant plant(rig_, PlantSettings{}, PlantState{});
  Estimator estimator(rig_, map_);
  std::vector<Observation> frames;
  frames.reserve(60);
  for (int k = 0; k < 60; ++k) {
    frames.push_back(seen(plant.state(), 1e-5));
    plant.step(wander(k, plant.state().droplet_position), rig_.cycle_s);
  }
  test_support::startCountingAllocations();
  for (int k = 2; k < 60; ++k) {
    estimator.correct(frames[static_cast<std::size_t>(k - 2)]);
    const Estimate& e = estimator.estimate(k * rig_.cycle_s);
    estimator.command(0.1 * e.droplet_position.norm() * Currents::Ones(), k * rig_.cycle_s);
  }
  EXPECT_EQ(test_support::stopCountingAllocations(), 0);
}

}  // namespace
}  // namespace ferro::estimation
