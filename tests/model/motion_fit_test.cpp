// Identifying the droplet's drag and force coefficient from its motion: coil steps on a plant
// whose droplet is not what the rig file says, ideal and with every effect of the plant on;
// per-coil gains; the coils' current lag; logs that cannot be fitted.

#include "ferro/model/motion_fit.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/rig.hpp"

namespace ferro {
namespace {

/// A log of coil steps, the way `ferro coils --sequence` drives a rig with the droplet in view:
/// one or two coils at a time, at 0.3-1.5 A, for 2-10 cycles each; the coil that pulls back
/// towards the centre is chosen once the droplet strays beyond 3 mm.
std::vector<MotionSample> coilStepLog(const Rig& rig, const PlantSettings& settings, double duration_s,
                                      std::uint64_t seed) {
  Plant plant(rig, settings, PlantState{});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> amplitude(0.3, 1.5), unit(0.0, 1.0);
  std::uniform_int_distribution<int> hold(2, 10), coil(0, kNumCoils - 1);
  std::vector<MotionSample> log;
  Currents currents = Currents::Zero();
  int left = 0;
  const long cycles = std::lround(duration_s / rig.cycle_s);
  for (long k = 0; k < cycles; ++k) {
    if (left-- <= 0) {
      currents.setZero();
      const Vec2 p = plant.state().droplet_position;
      int first = coil(rng);
      if (p.norm() > 3e-3) {
        double best = -2.0;
        for (int i = 0; i < kNumCoils; ++i) {
          const Vec2 axis(std::cos(rig.coils.angle_rad[i]), std::sin(rig.coils.angle_rad[i]));
          if (-axis.dot(p.normalized()) > best) {
            best = -axis.dot(p.normalized());
            first = i;
          }
        }
      }
      currents[first] = amplitude(rng);
      if (unit(rng) < 0.3) {
        // In the order GCC evaluated `coil[...] += sign * size` (ferro/model/random_draws.hpp): the
        // right of += first (C++17), its factors left to right.
        const double sign = unit(rng) < 0.5 ? -1.0 : 1.0;
        const double size = amplitude(rng);
        currents[coil(rng)] += sign * size;
      }
      currents = currents.cwiseMax(-rig.coils.max_current_a).cwiseMin(rig.coils.max_current_a);
      left = hold(rng);
    }
    MotionSample s;
    s.t_s = plant.state().t_s;
    s.seen = true;
    s.position = plant.state().droplet_position;
    s.sigma = plant.state().droplet_sigma;
    s.axis_angle_rad = std::atan2(plant.state().droplet_axis.y(), plant.state().droplet_axis.x());
    s.currents = currents;
    log.push_back(s);
    plant.step(currents, rig.cycle_s);
    // Well inside the dish, where the field map is the plant's.
    EXPECT_LT(plant.state().droplet_position.norm(), 15e-3);
  }
  return log;
}

struct Truth {
  double drag, force;
};

Truth truthOf(const Rig& rig, const PlantSettings& s) {
  return {rig.droplet.drag_n_s_per_m * s.drag_scale, rig.droplet.forceCoefficient() * s.force_scale};
}

TEST(MotionFitTest, RecoversDragAndForceOfAnIdealPlantFromCoilSteps) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  for (const auto& scales : {std::pair{1.4, 0.6}, std::pair{0.6, 1.4}, std::pair{1.0, 1.0}}) {
    PlantSettings s = reducedPlantSettings();
    s.drag_scale = scales.first;
    s.force_scale = scales.second;
    const Truth truth = truthOf(rig, s);
    const MotionFit fit = fitDropletMotion(coilStepLog(rig, s, 30.0, 3), map, rig.droplet.massKg());
    std::printf(
        "drag x%.1f, force x%.1f: k_d %.4e (true %.4e) ± %.2f %%, k %.4e (true %.4e) ± %.2f %%, residual %.2g mm\n",
        scales.first, scales.second, fit.drag_n_s_per_m, truth.drag, 100 * fit.drag_rel_error, fit.force_coefficient,
        truth.force, 100 * fit.force_rel_error, fit.residual_rms_m * 1e3);
    EXPECT_NEAR(fit.drag_n_s_per_m / truth.drag, 1.0, 1e-3);
    EXPECT_NEAR(fit.force_coefficient / truth.force, 1.0, 1e-3);
    EXPECT_LT(fit.drag_rel_error, 1e-3);
    EXPECT_LT(fit.residual_rms_m, 1e-8);
  }
}

TEST(MotionFitTest, RecoversDragAndForceWithinFivePercentOnTheFullPlant) {
  // Every effect of the plant on (its defaults, docs/plant.md): the wandering disturbance,
  // the coils' gain errors, lag and quantisation, the finite footprint, the saturating
  // magnetisation, the drag's anisotropy with the lagging shape; the fit models the coils' lag,
  // the drag's anisotropy and per-coil gains, and differences away the disturbance.
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  for (const auto& scales : {std::pair{1.4, 0.6}, std::pair{0.6, 1.4}, std::pair{1.4, 1.4}, std::pair{0.6, 0.6}}) {
    PlantSettings s;
    s.drag_scale = scales.first;
    s.force_scale = scales.second;
    const Truth truth = truthOf(rig, s);
    MotionFitSettings fit_settings;
    fit_settings.coil_time_constant_s = s.coil_time_constant_s;
    fit_settings.per_coil_gains = true;
    const MotionFit fit = fitDropletMotion(coilStepLog(rig, s, 60.0, 3), map, rig.droplet.massKg(), fit_settings);
    std::printf(
        "full plant, drag x%.1f, force x%.1f: k_d %+.2f %% (± %.2f %%), k %+.2f %% (± %.2f %%), anisotropy %.3f "
        "(plant %.1f)\n",
        scales.first, scales.second, 100 * (fit.drag_n_s_per_m / truth.drag - 1), 100 * fit.drag_rel_error,
        100 * (fit.force_coefficient / truth.force - 1), 100 * fit.force_rel_error, fit.drag_anisotropy_exponent,
        s.drag_anisotropy_exponent);
    EXPECT_NEAR(fit.drag_n_s_per_m / truth.drag, 1.0, 0.05);
    EXPECT_NEAR(fit.force_coefficient / truth.force, 1.0, 0.05);
    EXPECT_TRUE(fit.drag_anisotropy_fitted);
    EXPECT_NEAR(fit.drag_anisotropy_exponent, s.drag_anisotropy_exponent, 0.05);
  }
}

TEST(MotionFitTest, RecoversPerCoilGains) {
  const Rig rig = loadRig("paper");
  PlantSettings s = reducedPlantSettings();
  s.calibration_error = 0.08;
  s.seed = 11;
  s.drag_scale = 1.3;
  const Plant reference(rig, s, PlantState{});
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  MotionFitSettings fit_settings;
  fit_settings.disturbance_window_s = 0.0;
  fit_settings.per_coil_gains = true;
  const MotionFit fit = fitDropletMotion(coilStepLog(rig, s, 40.0, 5), map, rig.droplet.massKg(), fit_settings);
  // The plant's gains, normalised like the fit's to a geometric mean of one; k takes the rest.
  Currents truth;
  for (int i = 0; i < kNumCoils; ++i) {
    FieldJet unit, scaled;
    map.evaluate(Vec2::Zero(), 0, unit);
    reference.trueFieldMap().evaluate(Vec2::Zero(), 0, scaled);
    truth[i] = scaled.b.col(i).norm() / unit.b.col(i).norm();
  }
  const double mean = truth.array().log().mean();
  for (int i = 0; i < kNumCoils; ++i) {
    EXPECT_TRUE(fit.gain_fitted[i]);
    EXPECT_NEAR(fit.gains[i], truth[i] / std::exp(mean), 2e-3) << "coil " << i + 1;
    EXPECT_LT(fit.gain_rel_errors[i], 2e-3);
  }
  EXPECT_NEAR(fit.force_coefficient / (rig.droplet.forceCoefficient() * std::exp(2.0 * mean)), 1.0, 3e-3);
  EXPECT_NEAR(fit.drag_n_s_per_m / (rig.droplet.drag_n_s_per_m * 1.3), 1.0, 2e-3);
}

TEST(MotionFitTest, TheCoilsCurrentLagMustBeModelledToFindTheTimeConstant) {
  const Rig rig = loadRig("paper");
  PlantSettings s = reducedPlantSettings();
  s.coil_time_constant_s = 0.005;
  // The plant holds each sub-step's current at its end value; finer steps make its lag the
  // continuous exponential the fit models (at 0.5 ms that shifts k_d by ≈ 0.7 %).
  s.substep_s = 5e-5;
  s.drag_scale = 0.6;
  s.force_scale = 1.4;
  const Truth truth = truthOf(rig, s);
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const std::vector<MotionSample> log = coilStepLog(rig, s, 30.0, 7);
  MotionFitSettings fit_settings;
  fit_settings.disturbance_window_s = 0.0;
  fit_settings.coil_time_constant_s = 0.005;
  const MotionFit modelled = fitDropletMotion(log, map, rig.droplet.massKg(), fit_settings);
  fit_settings.coil_time_constant_s = 0.0;
  const MotionFit ignored = fitDropletMotion(log, map, rig.droplet.massKg(), fit_settings);
  std::printf("5 ms coil lag modelled: k_d %+.2f %%, k %+.2f %%; ignored: k_d %+.2f %%, k %+.2f %%\n",
              100 * (modelled.drag_n_s_per_m / truth.drag - 1), 100 * (modelled.force_coefficient / truth.force - 1),
              100 * (ignored.drag_n_s_per_m / truth.drag - 1), 100 * (ignored.force_coefficient / truth.force - 1));
  EXPECT_NEAR(modelled.drag_n_s_per_m / truth.drag, 1.0, 1e-3);
  EXPECT_NEAR(modelled.force_coefficient / truth.force, 1.0, 1e-3);
  // Ignored, the lag reads as a longer time constant: a smaller drag.
  EXPECT_LT(ignored.drag_n_s_per_m / truth.drag, 0.9);
  EXPECT_GT(ignored.residual_rms_m, 10.0 * modelled.residual_rms_m);
}

TEST(MotionFitTest, LogsThatCannotBeFittedAreRefused) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  std::vector<MotionSample> log = coilStepLog(rig, reducedPlantSettings(), 2.0, 1);
  log.resize(15);
  EXPECT_THROW(fitDropletMotion(log, map, rig.droplet.massKg()), InputError);
  log = coilStepLog(rig, reducedPlantSettings(), 4.0, 1);
  for (MotionSample& m : log) m.currents.setZero();
  EXPECT_THROW(fitDropletMotion(log, map, rig.droplet.massKg()), InputError);
  // Mirrored through its start, the droplet runs away from every pull (as with coils wired
  // the wrong way round, or numbered unlike the rig file).
  log = coilStepLog(rig, reducedPlantSettings(), 4.0, 1);
  for (MotionSample& m : log) m.position = 2.0 * log.front().position - m.position;
  EXPECT_THROW(fitDropletMotion(log, map, rig.droplet.massKg()), InputError);
}

}  // namespace
}  // namespace ferro
