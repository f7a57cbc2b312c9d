#include "ferro/app/simulation.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "ferro/app/controllers.hpp"
#include "ferro/app/run_log.hpp"
#include "ferro/app/run_metrics.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/plant.hpp"

namespace ferro::app {
namespace {

/// Separates the camera-noise stream from the plant's own random draws of the same seed.
constexpr std::uint64_t kCameraStreamSalt = 0x9E3779B97F4A7C15ULL;

double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

/// What the camera saw: the plant state blurred by seeded noise, handed on `latency` cycles late.
class DelayedMeasurement {
 public:
  DelayedMeasurement(double noise_m, int latency_cycles, std::uint64_t seed, double cycle_s)
      : noise_(0.0, noise_m), history_(static_cast<std::size_t>(latency_cycles) + 2),
        rng_(seed ^ kCameraStreamSalt), cycle_s_(cycle_s) {}

  /// Records the frame of this cycle and returns the estimate the controller may use now.
  const Estimate& observe(const PlantState& s) {
    Estimate& frame = history_[next_ % history_.size()];
    frame.t_s = s.t_s;
    frame.droplet_position = s.droplet_position + Vec2(noise_(rng_), noise_(rng_));
    frame.droplet_sigma = s.droplet_sigma;
    frame.droplet_axis = s.droplet_axis;
    frame.has_ball = s.has_ball;
    frame.ball_position = s.ball_position + Vec2(noise_(rng_), noise_(rng_));
    ++next_;
    const std::size_t latency = history_.size() - 2;
    const std::size_t newest_usable = next_ - 1 - std::min(latency, next_ - 1);
    estimate_ = history_[newest_usable % history_.size()];
    // Velocity from the two newest usable frames; the first frames have none.
    if (newest_usable >= 1) {
      const Estimate& before = history_[(newest_usable - 1) % history_.size()];
      estimate_.droplet_velocity = (estimate_.droplet_position - before.droplet_position) / cycle_s_;
      estimate_.ball_velocity = (estimate_.ball_position - before.ball_position) / cycle_s_;
    }
    return estimate_;
  }

 private:
  std::normal_distribution<double> noise_;
  std::vector<Estimate> history_;
  std::mt19937_64 rng_;
  double cycle_s_;
  std::size_t next_ = 0;
  Estimate estimate_;
};

double axisAngle(const Vec2& axis) { return std::atan2(axis.y(), axis.x()); }

}  // namespace

nlohmann::json runSimulation(const Scenario& scenario, const SimulationOptions& options) {
  ControllerBundle bundle = makeController(options.controller, scenario, options.settings);
  mpc::Controller& controller = *bundle.controller;
  const mpc::Reference reference = scenario.reference();
  const Rig& rig = scenario.rig;
  const double dt = rig.cycle_s;
  const int cycles = static_cast<int>(std::llround(scenario.duration_s / dt));

  std::filesystem::create_directories(options.out_dir);
  RunLog log((std::filesystem::path(options.out_dir) / "log.csv").string());

  PlantState initial;
  initial.droplet_position = scenario.initial_droplet;
  initial.has_ball = scenario.has_ball;
  initial.ball_position = scenario.initial_ball;
  Plant plant(rig, scenario.plant, initial);
  DelayedMeasurement camera(scenario.camera_noise_m, scenario.latency_cycles, scenario.plant.seed, dt);

  RunInfo info;
  info.scenario = scenario.name;
  info.controller = controller.name();
  info.seed = scenario.plant.seed;
  info.duration_s = cycles * dt;
  info.cycle_s = dt;
  info.has_angle_reference = scenario.deformation.mode != mpc::DeformationMode::kNone;
  info.transport = scenario.task == TaskKind::kTransport;
  RunMetrics metrics(info, cycles);

  CycleRecord record;
  for (int k = 0; k < cycles; ++k) {
    const auto cycle_start = std::chrono::steady_clock::now();
    const double t = k * dt;
    const PlantState& state = plant.state();
    const Estimate& estimate = camera.observe(state);
    const mpc::Command& command = controller.step(estimate, t);
    const double cycle_ms = elapsedMs(cycle_start);

    const mpc::ReferenceSample ref = reference.sample(t);
    record.t_s = t;
    record.droplet = state.droplet_position;
    record.droplet_angle_rad = axisAngle(state.droplet_axis);
    record.droplet_sigma = state.droplet_sigma;
    record.estimate = estimate.droplet_position;
    record.has_ball = state.has_ball;
    record.ball = state.ball_position;
    record.reference = ref.path.position;
    record.currents = command.currents;
    record.power_w = rig.coils.resistance_ohm * command.currents.squaredNorm();
    record.solve_ms = command.solve_ms;
    record.status = mpc::toString(command.status);
    record.iterations = command.iterations;
    record.has_ref_angle = ref.has_deformation;
    record.ref_angle_deg = axisAngle(ref.axis) * 180.0 / M_PI;
    log.write(record);

    metrics.addCycle(command.currents, record.power_w, command.solve_ms, cycle_ms,
                     command.fallback, cycle_ms > dt * 1e3, estimate.lost);
    if (t >= scenario.settle_s) {
      metrics.addDropletError((state.droplet_position - ref.path.position).norm());
      if (ref.has_deformation) {
        metrics.addAngleError(axialAngleDifference(axisAngle(state.droplet_axis), axisAngle(ref.axis)));
      }
    }
    plant.step(command.currents, dt);
  }

  nlohmann::json summary = metrics.summary();
  const std::filesystem::path summary_path = std::filesystem::path(options.out_dir) / "summary.json";
  std::ofstream out(summary_path);
  out << summary.dump(2) << "\n";
  if (!out) throw std::runtime_error(summary_path.string() + ": cannot write the summary");
  return summary;
}

}  // namespace ferro::app
