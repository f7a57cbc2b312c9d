// Per-coil gains from the droplet's axis: the open-loop axis's sensitivities against finite
// differences, their zero sum (a common gain turns nothing), and the identifier learning a
// calibration error from a droplet whose axis follows the true field.

#include "ferro/estimation/coil_gain_identifier.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::estimation {
namespace {

constexpr double kAxisTimeConstantS = 0.04;
constexpr double kHoldFieldT = 1e-4;
constexpr double kCycleS = 0.02;

class CoilGainIdentifierTest : public ::testing::Test {
 protected:
  CoilGainIdentifierTest() : rig_(loadRig("paper")), map_(MonopoleFieldMap::fromRig(rig_)) {}

  /// The field matrix at p with each coil's column times its gain.
  FieldMatrix fieldMatrix(const Vec2& p, const Currents& gains) {
    map_.evaluate(p, 0, jet_);
    return jet_.b * gains.asDiagonal();
  }
  /// On the paper's circle, moving at 0.2 rad/s.
  static Vec2 position(double t) { return 13.2e-3 * Vec2(std::cos(0.2 * t), std::sin(0.2 * t)); }
  /// A new random pattern every 0.2 s.
  const Currents& currents(int cycle) {
    if (cycle % 10 == 0) currents_ = Currents::NullaryExpr([&] { return current_(rng_); });
    return currents_;
  }

  Rig rig_;
  MonopoleFieldMap map_;
  FieldJet jet_;
  std::mt19937_64 rng_{3};
  std::uniform_real_distribution<double> current_{-1.5, 1.5};
  Currents currents_ = Currents::Zero();
};

TEST_F(CoilGainIdentifierTest, TheSensitivitiesMatchFiniteDifferencesAndSumToZero) {
  Currents log_gains;
  log_gains << 0.05, -0.03, 0.02, 0.0, -0.04;
  const double step = 1e-6;
  const auto run = [&](const Currents& logs) {
    OpenLoopAxis axis;
    CoilGainIdentifier::restart(axis, 0.3);
    for (int k = 0; k < 40; ++k) {
      propagateOpenLoopAxis(axis, fieldMatrix(position(k * kCycleS), logs.array().exp()), currents(k), kCycleS,
                            kAxisTimeConstantS, kHoldFieldT);
    }
    return axis;
  };
  rng_.seed(3);
  const OpenLoopAxis at = run(log_gains);
  EXPECT_NEAR(at.sensitivity.sum(), 0.0, 1e-12);
  EXPECT_GT(at.sensitivity.norm(), 1e-2);
  for (int i = 0; i < kNumCoils; ++i) {
    Currents up = log_gains, down = log_gains;
    up[i] += step;
    down[i] -= step;
    rng_.seed(3);
    const double plus = run(up).angle_rad;
    rng_.seed(3);
    const double minus = run(down).angle_rad;
    EXPECT_NEAR(at.sensitivity[i], (plus - minus) / (2.0 * step), 1e-6) << "coil " << i + 1;
  }
}

TEST_F(CoilGainIdentifierTest, LearnsEachCoilsGainFromTheAxisWithinTenSeconds) {
  Currents truth;
  truth << 1.08, 0.93, 1.04, 0.97, 1.0;
  const Currents true_logs = truth.array().log();
  const Currents true_differential = true_logs.array() - true_logs.mean();
  CoilGainIdentifier identifier{CoilGainSettings{}};
  OpenLoopAxis model, plant;
  std::normal_distribution<double> noise(0.0, 0.01);
  CoilGainIdentifier::restart(model, 0.0);
  CoilGainIdentifier::restart(plant, 0.0);
  double learnt_by_s = -1.0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * kCycleS;
    identifier.correct(model, plant.angle_rad + noise(rng_), 0.01 * 0.01);
    identifier.adapt(kCycleS);
    const Currents learnt = identifier.gains().array().log();
    const double error = (learnt.array() - learnt.mean() - true_differential.array()).abs().maxCoeff();
    if (error < 0.01 && learnt_by_s < 0.0) learnt_by_s = t;
    if (error >= 0.01) learnt_by_s = -1.0;
    const Currents& i = currents(k);
    propagateOpenLoopAxis(plant, fieldMatrix(position(t), truth), i, kCycleS, kAxisTimeConstantS, kHoldFieldT);
    propagateOpenLoopAxis(model, fieldMatrix(position(t), identifier.gains()), i, kCycleS, kAxisTimeConstantS,
                          kHoldFieldT);
  }
  const Currents learnt = identifier.gains().array().log();
  std::printf("learnt ln gains %s (true, less their mean: %s); within 0.01 from %.2f s\n",
              ::testing::PrintToString(learnt.transpose()).c_str(),
              ::testing::PrintToString(true_differential.transpose()).c_str(), learnt_by_s);
  EXPECT_GE(learnt_by_s, 0.0);
  EXPECT_LT(learnt_by_s, 10.0);
  // Nothing shows a gain common to all coils: the estimates keep a zero mean.
  EXPECT_NEAR(learnt.mean(), 0.0, 1e-9);
  // And what is learnt is handed on, at the rate limit.
  EXPECT_LT((identifier.handedGains() - identifier.gains()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(identifier.spreads().maxCoeff(), CoilGainSettings{}.excited_std);
}

TEST_F(CoilGainIdentifierTest, AnAxisThatLostTheDropletsRestartsAndTeachesNothing) {
  CoilGainIdentifier identifier{CoilGainSettings{}};
  OpenLoopAxis model;
  CoilGainIdentifier::restart(model, 0.0);
  for (int k = 0; k < 20; ++k) {
    propagateOpenLoopAxis(model, fieldMatrix(position(0.0), Currents::Ones()), currents(k), kCycleS, kAxisTimeConstantS,
                          kHoldFieldT);
  }
  const double pushed = model.angle_rad + 1.0;  // a push turned the droplet 57°
  identifier.correct(model, pushed, 0.01 * 0.01);
  EXPECT_DOUBLE_EQ(model.angle_rad, pushed);
  EXPECT_EQ(model.sensitivity, Currents::Zero());
  EXPECT_EQ(identifier.gains(), Currents::Ones());
}

TEST_F(CoilGainIdentifierTest, WithoutExcitationTheHandedGainsStayOne) {
  CoilGainIdentifier identifier{CoilGainSettings{}};
  for (int k = 0; k < 1000; ++k) identifier.adapt(kCycleS);
  EXPECT_EQ(identifier.handedGains(), Currents::Ones());
  EXPECT_NEAR(identifier.spreads().maxCoeff(), CoilGainSettings{}.prior_std * std::sqrt(0.8), 1e-3);
}

TEST_F(CoilGainIdentifierTest, RefusesSettingsThatCannotWork) {
  const auto refused = [](auto change) {
    CoilGainSettings settings;
    change(settings);
    EXPECT_THROW(CoilGainIdentifier{settings}, std::invalid_argument);
  };
  refused([](CoilGainSettings& s) { s.prior_std = 0.0; });
  refused([](CoilGainSettings& s) { s.min_gain = 1.1; });
  refused([](CoilGainSettings& s) { s.max_gain = 0.9; });
  refused([](CoilGainSettings& s) { s.min_sigma = 0.5; });
  refused([](CoilGainSettings& s) { s.restart_residual_rad = 0.0; });
}

}  // namespace
}  // namespace ferro::estimation
