#include "ferro/app/simulation.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <stdexcept>

#include "ferro/app/controllers.hpp"
#include "ferro/app/overlay.hpp"
#include "ferro/app/run_log.hpp"
#include "ferro/app/run_metrics.hpp"
#include "ferro/app/tracks_csv.hpp"
#include "ferro/estimation/estimator.hpp"
#include "ferro/estimation/tracker.hpp"
#include "ferro/hardware/sim_camera.hpp"
#include "ferro/hardware/video_recorder.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/plant.hpp"

namespace ferro::app {
namespace {

/// Separates the camera's random streams from the plant's own draws of the same seed.
constexpr std::uint64_t kCameraStreamSalt = 0x9E3779B97F4A7C15ULL;
/// Without camera noise the estimator still needs a measurement variance: a micrometre.
constexpr double kMinPositionNoiseM = 1e-6;

double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

/// The observation without images: the plant's state with seeded noise on the positions.
class NoisyObserver {
 public:
  NoisyObserver(double noise_m, std::uint64_t seed) : noise_(0.0, noise_m), rng_(seed ^ kCameraStreamSalt) {}

  estimation::Observation observe(const PlantState& s) {
    estimation::Observation o;
    o.t_s = s.t_s;
    o.lost = false;
    o.confidence = 1.0;
    o.droplet_position = s.droplet_position + Vec2(noise_(rng_), noise_(rng_));
    o.droplet_sigma = s.droplet_sigma;
    o.droplet_axis = s.droplet_axis;
    o.ball_found = s.has_ball;
    o.ball_position = s.ball_position + Vec2(noise_(rng_), noise_(rng_));
    return o;
  }

 private:
  std::normal_distribution<double> noise_;
  std::mt19937_64 rng_;
};

double axisAngle(const Vec2& axis) { return std::atan2(axis.y(), axis.x()); }

void checkVideoOptions(const SimulationOptions& options) {
  for (const std::string* path : {&options.video_path, &options.overlay_path}) {
    if (path->empty()) continue;
    if (!options.camera) throw std::invalid_argument(*path + ": videos need the camera in the loop (drop --no-camera)");
    hardware::VideoRecorder::checkPath(*path);
  }
}

}  // namespace

nlohmann::json runSimulation(const Scenario& scenario, const SimulationOptions& options) {
  checkVideoOptions(options);
  ControllerBundle bundle = makeController(options.controller, scenario, options.settings);
  mpc::Controller& controller = *bundle.controller;
  const mpc::Reference reference = scenario.reference();
  const Rig& rig = scenario.rig;
  const double dt = rig.cycle_s;
  const int cycles = static_cast<int>(std::llround(scenario.duration_s / dt));
  const int latency = scenario.latency_cycles;

  std::filesystem::create_directories(options.out_dir);
  const std::filesystem::path out_dir(options.out_dir);
  RunLog log((out_dir / "log.csv").string());

  PlantState initial;
  initial.droplet_position = scenario.initial_droplet;
  initial.has_ball = scenario.has_ball;
  initial.ball_position = scenario.initial_ball;
  Plant plant(rig, scenario.plant, initial);

  estimation::EstimatorSettings estimator_settings;
  if (!options.camera) estimator_settings.position_noise_m = std::max(scenario.camera_noise_m, kMinPositionNoiseM);
  estimation::Estimator estimator(rig, *bundle.map, estimator_settings);

  NoisyObserver noisy(scenario.camera_noise_m, scenario.plant.seed);
  std::optional<hardware::SimCamera> camera;
  std::optional<estimation::Tracker> tracker;
  std::optional<TracksCsv> tracks;
  std::optional<hardware::VideoRecorder> video;
  std::optional<hardware::VideoRecorder> overlay_video;
  std::optional<Overlay> overlay;
  if (options.camera) {
    hardware::SimCameraSettings camera_settings;
    camera_settings.seed = scenario.plant.seed ^ kCameraStreamSalt;
    camera.emplace(rig, camera_settings);
    tracker.emplace(rig);
    tracks.emplace((out_dir / "tracks.csv").string());
    const cv::Size size(rig.camera.width_px, rig.camera.height_px);
    if (!options.video_path.empty()) video.emplace(options.video_path, rig.camera.fps, size);
    if (!options.overlay_path.empty()) {
      overlay_video.emplace(options.overlay_path, rig.camera.fps, size);
      overlay.emplace(rig, reference, scenario.duration_s, cycles);
    }
  }

  RunInfo info;
  info.scenario = scenario.name;
  info.controller = controller.name();
  info.seed = scenario.plant.seed;
  info.duration_s = cycles * dt;
  info.cycle_s = dt;
  info.has_angle_reference = scenario.deformation.mode != mpc::DeformationMode::kNone;
  info.transport = scenario.task == TaskKind::kTransport;
  RunMetrics metrics(info, cycles);

  // What the tracker saw in frame k reaches the estimator at cycle k + latency.
  std::vector<estimation::Observation> in_flight(static_cast<std::size_t>(latency) + 1);
  hardware::Frame frame;
  cv::Mat annotated;
  CycleRecord record;
  for (int k = 0; k < cycles; ++k) {
    const double t = k * dt;
    const PlantState& state = plant.state();
    if (camera) {
      camera->setScene(state);
      camera->grab(frame);
    }
    const auto cycle_start = std::chrono::steady_clock::now();
    estimation::Observation& seen = in_flight[static_cast<std::size_t>(k) % in_flight.size()];
    seen = camera ? tracker->track(frame.image, t) : noisy.observe(state);
    const int used_frame = k - latency;
    const estimation::Observation& used = in_flight[static_cast<std::size_t>(std::max(used_frame, 0)) % in_flight.size()];
    // The first frame also stands in for the cycles before it arrives; it is folded in once.
    if (used_frame > 0 || k == 0) estimator.correct(used);
    const Estimate& estimate = estimator.estimate(t);
    const mpc::Command& command = controller.step(estimate, t);
    estimator.command(command.currents, t);
    const double cycle_ms = elapsedMs(cycle_start);

    const mpc::ReferenceSample ref = reference.sample(t);
    if (tracks) tracks->write(k, seen);
    if (video) video->write(frame.image);
    if (overlay) {
      overlay->draw(frame.image, seen, ref, command.predicted, t, annotated);
      overlay_video->write(annotated);
    }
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
                     command.fallback, cycle_ms > dt * 1e3, used.lost);
    if (t >= scenario.settle_s) {
      metrics.addDropletError((state.droplet_position - ref.path.position).norm());
      if (ref.has_deformation) {
        metrics.addAngleError(axialAngleDifference(axisAngle(state.droplet_axis), axisAngle(ref.axis)));
      }
    }
    plant.step(command.currents, dt);
  }

  nlohmann::json summary = metrics.summary();
  const std::filesystem::path summary_path = out_dir / "summary.json";
  std::ofstream out(summary_path);
  out << summary.dump(2) << "\n";
  if (!out) throw std::runtime_error(summary_path.string() + ": cannot write the summary");
  return summary;
}

}  // namespace ferro::app
