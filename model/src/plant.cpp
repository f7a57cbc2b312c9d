#include "ferro/model/plant.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/object_contacts.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro {

namespace {

/// Below this argument 3 L(x)/x comes from its series: coth(x) - 1/x loses ≈ 3 eps / x² to
/// cancellation there, while the series' first omitted term, 6 x⁸ / 93555, is below 1e-12.
constexpr double kLangevinSeriesBelow = 0.1;

/// 3 L(x) / x with L(x) = coth(x) - 1/x: the Langevin magnetisation relative to its linear
/// initial slope, 1 at x = 0 and falling as the droplet saturates.
double langevinRatio(double x) {
  if (x < kLangevinSeriesBelow) {
    const double x2 = x * x;
    return 1.0 - x2 / 15.0 + 2.0 * x2 * x2 / 315.0 - x2 * x2 * x2 / 1575.0;
  }
  return 3.0 * (1.0 / std::tanh(x) - 1.0 / x) / x;
}

/// A node of a quadrature rule on the unit disc; weights are area fractions.
struct DiscNode {
  double xi;
  double eta;
  double weight;
};

/// The 7-point rule for the unit disc that is exact for polynomials up to degree 5 (Radon):
/// the centre with 1/4 and a hexagon at radius sqrt(2/3) with 1/8 each. An affine map keeps
/// area fractions, so the same weights serve the deformed ellipse.
std::array<DiscNode, 7> discRule() {
  const double radius = std::sqrt(2.0 / 3.0);
  std::array<DiscNode, 7> nodes{};
  nodes[0] = {0.0, 0.0, 0.25};
  for (size_t k = 1; k < nodes.size(); ++k) {
    const double angle = M_PI / 3.0 * static_cast<double>(k - 1);
    nodes[k] = {radius * std::cos(angle), radius * std::sin(angle), 0.125};
  }
  return nodes;
}

const std::array<DiscNode, 7> kDiscRule = discRule();

/// Fraction of the way a first-order lag with time constant tau closes in h; 0 = instant.
double lagFraction(double h, double tau) { return tau > 0.0 ? -std::expm1(-h / tau) : 1.0; }

/// Half-width of the footprint along the unit vector u (its support function).
double reach(const Footprint& f, const Vec2& u) {
  const double along = f.a * u.dot(f.axis);
  const double across = f.b * (f.axis.x() * u.y() - f.axis.y() * u.x());
  return std::hypot(along, across);
}

/// A smooth max(0, magnitude - threshold) of onset width w: a softplus shifted to vanish at
/// magnitude 0, so that a body nothing pushes stays exactly where it is. It is magnitude -
/// threshold well above the threshold and creeps only ~ w e^(-threshold/w) below it.
double beyondThreshold(double magnitude, double threshold, double w) {
  return std::max(0.0, w * (softplus((magnitude - threshold) / w) - softplus(-threshold / w)));
}

/// Sub-steps of at most h that make up dt; the last one is shorter.
long long substepCount(double dt, double h) {
  long long n = static_cast<long long>(std::ceil(dt / h));
  // When dt is a multiple of h, dt / h may round up past the integer; that would leave a last
  // sub-step of (almost) zero length.
  if (n > 1 && static_cast<double>(n - 1) * h >= dt) --n;
  return std::max(n, 1LL);
}

[[noreturn]] void reject(const std::string& what) { throw std::invalid_argument("Plant: " + what); }

void requireNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    reject(fmt::format("{} must be finite and >= 0 (got {})", name, value));
  }
}

void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    reject(fmt::format("{} must be finite and > 0 (got {})", name, value));
  }
}

/// The plant's scene: the given one, or the rig's ball when the state has one and no scene came.
Scene sceneFor(const Rig& rig, const PlantState& initial, const Scene& scene) {
  if (scene.objects.empty() && initial.has_ball) {
    Scene one = oneBallScene(rig);
    one.obstacles = scene.obstacles;
    return one;
  }
  return scene;
}

void validateScene(const Rig& rig, const Scene& scene, const PlantSettings& s, const PlantState& initial) {
  const int count = static_cast<int>(scene.objects.size());
  if (count > kMaxObjects) reject(fmt::format("the scene holds {} objects, at most {}", count, kMaxObjects));
  requirePositive(s.object_contact_stiffness_n_per_m, "settings.object_contact_stiffness_n_per_m");
  requirePositive(s.object_contact_smoothing_m, "settings.object_contact_smoothing_m");
  for (const SceneObject& object : scene.objects) {
    requirePositive(object.diameter_m, ("scene object " + object.id + " diameter_m").c_str());
    requirePositive(object.drag_n_s_per_m, ("scene object " + object.id + " drag_n_s_per_m").c_str());
    requireNonNegative(object.friction_n, ("scene object " + object.id + " friction_n").c_str());
  }
  for (const Obstacle& obstacle : scene.obstacles) {
    if (!obstacle.from.allFinite() || !obstacle.to.allFinite()) reject("obstacle ends must be finite");
    requirePositive(obstacle.radius_m, "obstacle radius_m");
  }
  if (initial.has_ball && initial.object_count == 0 && count == 1) return;
  if (initial.object_count != count) {
    reject(fmt::format("initial object_count {} differs from the scene's {} objects", initial.object_count, count));
  }
  for (int i = 0; i < count; ++i) {
    if (!initial.objects[static_cast<std::size_t>(i)].position.allFinite())
      reject("initial object positions must be finite");
  }
  // An object held by the droplet, two neighbours and a wall at once must still step stably.
  if (count > 1 || !scene.obstacles.empty()) {
    for (const SceneObject& object : scene.objects) {
      const double stiffness =
          rig.ball.contact_stiffness_n_per_m + 2.0 * s.object_contact_stiffness_n_per_m + s.dish_wall_stiffness_n_per_m;
      if (s.substep_s * stiffness >= 2.0 * object.drag_n_s_per_m) {
        reject(
            fmt::format("settings.substep_s {} s is too long for object {}: it must stay below 2 * its drag / the "
                        "stiffness of its contacts = {} s",
                        s.substep_s, object.id, 2.0 * object.drag_n_s_per_m / stiffness));
      }
    }
  }
}

const PlantSettings& validated(const Rig& rig, const PlantSettings& s, const PlantState& initial) {
  requirePositive(s.substep_s, "settings.substep_s");
  requireNonNegative(s.shape_time_constant_s, "settings.shape_time_constant_s");
  requireNonNegative(s.axis_time_constant_s, "settings.axis_time_constant_s");
  requireNonNegative(s.axis_hold_field_t, "settings.axis_hold_field_t");
  requireNonNegative(s.drag_anisotropy_exponent, "settings.drag_anisotropy_exponent");
  requireNonNegative(s.coil_time_constant_s, "settings.coil_time_constant_s");
  requireNonNegative(s.current_quantum_a, "settings.current_quantum_a");
  requireNonNegative(s.calibration_error, "settings.calibration_error");
  requireNonNegative(s.dish_wall_stiffness_n_per_m, "settings.dish_wall_stiffness_n_per_m");
  requirePositive(s.ball_friction_width, "settings.ball_friction_width");
  requireNonNegative(s.disturbance_force_n, "settings.disturbance_force_n");
  requirePositive(s.disturbance_time_constant_s, "settings.disturbance_time_constant_s");
  requireNonNegative(s.pinning_static_force_n, "settings.pinning_static_force_n");
  requireNonNegative(s.pinning_sliding_force_n, "settings.pinning_sliding_force_n");
  if (s.pinning_sliding_force_n > s.pinning_static_force_n) {
    reject(
        fmt::format("settings.pinning_sliding_force_n {:g} N exceeds pinning_static_force_n {:g} N: a contact line "
                    "holds at rest at least as hard as while it slides",
                    s.pinning_sliding_force_n, s.pinning_static_force_n));
  }
  requirePositive(s.pinning_release_speed_m_s, "settings.pinning_release_speed_m_s");
  requirePositive(s.pinning_onset_width, "settings.pinning_onset_width");
  requireNonNegative(s.pinning_heterogeneity, "settings.pinning_heterogeneity");
  if (s.ball_friction_n) requireNonNegative(*s.ball_friction_n, "settings.ball_friction_n");
  requireNonNegative(s.floor_slope_force_n, "settings.floor_slope_force_n");
  requirePositive(s.floor_correlation_length_m, "settings.floor_correlation_length_m");
  requireNonNegative(s.taper_gain, "settings.taper_gain");
  requirePositive(s.drag_scale, "settings.drag_scale");
  requirePositive(s.force_scale, "settings.force_scale");
  for (int coil : s.disabled_coils) {
    if (coil < 0 || coil >= kNumCoils) {
      reject(fmt::format("settings.disabled_coils: coil index {} outside 0..{} (indices are 0-based here)", coil,
                         kNumCoils - 1));
    }
  }
  std::array<int, kNumCoils> swaps{};
  for (const std::array<int, 2>& pair : s.swapped_coils) {
    for (int coil : pair) {
      if (coil < 0 || coil >= kNumCoils) {
        reject(fmt::format("settings.swapped_coils: coil index {} outside 0..{} (indices are 0-based here)", coil,
                           kNumCoils - 1));
      }
      ++swaps[static_cast<size_t>(coil)];
    }
    if (pair[0] == pair[1]) reject(fmt::format("settings.swapped_coils: coil {} swapped with itself", pair[0]));
  }
  for (int coil = 0; coil < kNumCoils; ++coil) {
    if (swaps[static_cast<size_t>(coil)] > 1) {
      reject(fmt::format("settings.swapped_coils: coil {} is in more than one pair", coil));
    }
  }
  std::array<int, kNumCoils> inversions{};
  for (int coil : s.inverted_coils) {
    if (coil < 0 || coil >= kNumCoils) {
      reject(fmt::format("settings.inverted_coils: coil index {} outside 0..{} (indices are 0-based here)", coil,
                         kNumCoils - 1));
    }
    if (++inversions[static_cast<size_t>(coil)] > 1) {
      reject(fmt::format("settings.inverted_coils: coil {} named twice", coil));
    }
  }

  requireNonNegative(rig.coils.max_current_a, "rig.coils.max_current_a");
  requirePositive(rig.droplet.massKg(), "rig droplet mass (volume_m3 * density_kg_m3)");
  requirePositive(rig.droplet.drag_n_s_per_m, "rig.droplet.drag_n_s_per_m");
  // The pinning force follows the speed explicitly, sub-step by sub-step: a speed change of dv
  // changes it by up to (static - sliding) / release speed * dv, which must not undo more
  // than the change itself within one sub-step of the droplet's inertia.
  if (!std::isfinite(s.volume_change_per_s)) reject("settings.volume_change_per_s must be finite");
  // A shrinking droplet reaches its smallest mass, and the check below must hold there too.
  const double lightest_kg = rig.droplet.massKg() * (s.volume_change_per_s < 0.0 ? kMinVolumeFraction : 1.0);
  const double pinning_slope = (s.pinning_static_force_n - s.pinning_sliding_force_n) / s.pinning_release_speed_m_s;
  if (s.substep_s * pinning_slope >= lightest_kg) {
    reject("settings.pinning_release_speed_m_s " + std::to_string(s.pinning_release_speed_m_s) +
           " m/s is too small for the sub-step: it must exceed substep_s * (static - sliding pinning force) / "
           "droplet mass = " +
           std::to_string(s.substep_s * (s.pinning_static_force_n - s.pinning_sliding_force_n) / lightest_kg) + " m/s");
  }
  requirePositive(rig.droplet.footprint_radius_m, "rig.droplet.footprint_radius_m");
  if (s.saturating_magnetisation) {
    requirePositive(rig.droplet.saturation_field_t, "rig.droplet.saturation_field_t");
  }
  if (s.dish_wall) requirePositive(rig.dish_diameter_m, "rig.dish_diameter_m");
  if (initial.has_ball || initial.object_count > 0 || s.dish_wall) {
    requirePositive(rig.ball.contact_smoothing_m, "rig.ball.contact_smoothing_m");
  }

  if (!initial.droplet_position.allFinite() || !initial.droplet_velocity.allFinite()) {
    reject("initial droplet position and velocity must be finite");
  }
  if (!(initial.droplet_sigma >= 1.0) || !std::isfinite(initial.droplet_sigma)) {
    reject(fmt::format("initial droplet_sigma must be finite and >= 1 (got {})", initial.droplet_sigma));
  }
  if (!initial.droplet_axis.allFinite() || initial.droplet_axis.norm() <= 0.0) {
    reject("initial droplet_axis must be a finite, non-zero vector");
  }
  if (!initial.droplet_taper.allFinite() || initial.droplet_taper.norm() > kMaxTeardropTaper) {
    reject("initial droplet_taper must be finite and at most " + std::to_string(kMaxTeardropTaper) + " long");
  }
  if (!initial.coil_currents.allFinite() || initial.coil_currents.cwiseAbs().maxCoeff() > rig.coils.max_current_a) {
    reject("initial coil_currents must be finite and within +-rig.coils.max_current_a");
  }
  if (initial.has_ball) {
    if (!initial.ball_position.allFinite()) reject("initial ball_position must be finite");
    requirePositive(rig.ball.diameter_m, "rig.ball.diameter_m");
    requirePositive(rig.ball.drag_n_s_per_m, "rig.ball.drag_n_s_per_m");
    requireNonNegative(rig.ball.friction_n, "rig.ball.friction_n");
    requireNonNegative(rig.ball.contact_stiffness_n_per_m, "rig.ball.contact_stiffness_n_per_m");
    const double longest_s = Plant::longestBallSubstep(rig, s);
    if (!(s.substep_s < longest_s)) {
      reject(
          fmt::format("settings.substep_s {} s is too long for the ball: it must stay below 2 * ball drag / contact "
                      "stiffness = {} s",
                      s.substep_s, longest_s));
    }
  }
  const Currents gains = Plant::calibrationGains(s);
  for (int i = 0; i < kNumCoils; ++i) {
    if (!(gains[i] > 0.0)) {
      reject(fmt::format("settings.calibration_error {} is so large that coil {} got a non-positive strength",
                         s.calibration_error, i));
    }
  }
  return s;
}

/// The true map as the driver's channels see it: each coil's calibration error, then the
/// wiring (swapped cables, coils wired the other way round).
MonopoleFieldMap wiredTrueMap(const Rig& rig, const PlantSettings& s, const Currents& gains) {
  std::array<int, kNumCoils> coil_of_channel{};
  for (int c = 0; c < kNumCoils; ++c) coil_of_channel[static_cast<size_t>(c)] = c;
  for (const std::array<int, 2>& pair : s.swapped_coils) {
    coil_of_channel[static_cast<size_t>(pair[0])] = pair[1];
    coil_of_channel[static_cast<size_t>(pair[1])] = pair[0];
  }
  Currents sign = Currents::Ones();
  for (int c = 0; c < kNumCoils; ++c) {
    for (int coil : s.inverted_coils) {
      if (coil_of_channel[static_cast<size_t>(c)] == coil) sign(c) = -1.0;
    }
  }
  return MonopoleFieldMap::fromRig(rig).withGains(gains).rewired(coil_of_channel, sign);
}

/// Keeps the disturbance's random stream apart from the calibration draws of the same seed.
constexpr std::uint64_t kDisturbanceStreamSalt = 0xD1B54A32D192ED03ULL;
/// The same for the floor's defects.
constexpr std::uint64_t kFloorStreamSalt = 0x8CB92BA72F3D8DD7ULL;

}  // namespace

Currents Plant::calibrationGains(const PlantSettings& settings) {
  // The same draws for the same seed.
  std::mt19937_64 generator(settings.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Currents gains;
  for (int i = 0; i < kNumCoils; ++i) gains[i] = 1.0 + settings.calibration_error * normal(generator);
  return gains;
}

double Plant::longestBallSubstep(const Rig& rig, const PlantSettings& settings) {
  // The over-damped ball is stepped explicitly, which is stable only while h k / c < 2.
  const double stiffest =
      std::max(rig.ball.contact_stiffness_n_per_m, settings.dish_wall ? settings.dish_wall_stiffness_n_per_m : 0.0);
  return stiffest > 0.0 ? 2.0 * rig.ball.drag_n_s_per_m / stiffest : std::numeric_limits<double>::infinity();
}

Plant::Plant(const Rig& rig, const PlantSettings& settings, const PlantState& initial, const Scene& scene)
    : rig_(rig),
      settings_(validated(rig, settings, initial)),
      true_map_(wiredTrueMap(rig, settings_, calibrationGains(settings_))),
      deformation_(rig.deformation),
      contact_{rig.ball.contact_stiffness_n_per_m, rig.ball.contact_smoothing_m},
      wall_{settings.dish_wall_stiffness_n_per_m, rig.ball.contact_smoothing_m},
      object_contact_{settings.object_contact_stiffness_n_per_m, settings.object_contact_smoothing_m},
      obstacle_contact_{settings.dish_wall_stiffness_n_per_m, settings.object_contact_smoothing_m},
      scene_(sceneFor(rig, initial, scene)),
      state_(initial),
      drag_(rig.droplet.drag_n_s_per_m * settings_.drag_scale),
      disturbance_rng_(settings.seed ^ kDisturbanceStreamSalt) {
  // Plane waves with Gaussian-distributed wavevectors of spread 1/l per axis and uniform
  // phases: their normalised sum has unit variance and the correlation exp(-r² / (2 l²)).
  std::mt19937_64 floor_rng(settings_.seed ^ kFloorStreamSalt);
  std::normal_distribution<double> wavenumber(0.0, 1.0 / settings_.floor_correlation_length_m);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  for (FloorField* field : {&floor_defects_, &floor_height_}) {
    for (FloorWave& wave : *field) {
      wave.wavevector = drawVec2([&] { return wavenumber(floor_rng); });
      wave.phase = phase(floor_rng);
    }
  }
  for (int coil : settings_.disabled_coils) enabled_[coil] = 0.0;
  state_.droplet_axis.normalize();
  state_.coil_currents = state_.coil_currents.cwiseProduct(enabled_);
  validateScene(rig_, scene_, settings_, initial);
  if (initial.object_count == 0 && initial.has_ball) {
    state_.objects[0] = ObjectState{initial.ball_position, initial.ball_velocity, initial.contact_force};
  }
  state_.object_count = static_cast<int>(scene_.objects.size());
  for (std::size_t k = 0; k < scene_.objects.size(); ++k) {
    const SceneObject& object = scene_.objects[k];
    object_weight_share_[k] = weightRelativeToRigBall(rig_, object.shape, object.diameter_m);
    object_friction_n_[k] =
        settings_.ball_friction_n ? *settings_.ball_friction_n * object_weight_share_[k] : object.friction_n;
  }
  mirrorBall();
}

void Plant::mirrorBall() {
  state_.has_ball = state_.object_count > 0;
  if (!state_.has_ball) return;
  state_.ball_position = state_.objects[0].position;
  state_.ball_velocity = state_.objects[0].velocity;
  state_.contact_force = state_.objects[0].contact_force;
}

void Plant::step(const Currents& command, double dt_s) {
  if (!command.allFinite()) throw std::invalid_argument("Plant::step: command must be finite");
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("Plant::step: dt_s must be finite and >= 0");
  }
  if (dt_s == 0.0) return;
  const Currents target = driverOutput(command);
  const double h = settings_.substep_s;
  const long long n = substepCount(dt_s, h);
  for (long long i = 0; i + 1 < n; ++i) substep(target, h);
  substep(target, dt_s - static_cast<double>(n - 1) * h);
  state_.t_s += dt_s;
}

Currents Plant::driverOutput(const Currents& command) const {
  const double limit = rig_.coils.max_current_a;
  const double quantum = settings_.current_quantum_a;
  Currents out;
  for (int i = 0; i < kNumCoils; ++i) {
    double current = std::clamp(command[i], -limit, limit) * enabled_[i];
    if (quantum > 0.0) {
      double steps = std::round(current / quantum);
      // The nearest level may lie beyond a limit that is not a multiple of the quantum.
      if (std::abs(steps * quantum) > limit) steps = std::trunc(current / quantum);
      current = steps * quantum;
    }
    out[i] = current;
  }
  return out;
}

void Plant::substep(const Currents& target, double h) {
  // (a) Each coil's current lags its driver output by L/R.
  state_.coil_currents += lagFraction(h, settings_.coil_time_constant_s) * (target - state_.coil_currents);

  // (b) The shape follows the field at the centre (and, for the teardrop, its gradient).
  const bool taper = settings_.taper_gain > 0.0;
  true_map_.evaluate(state_.droplet_position, taper ? 1 : 0, jet_);
  const Vec2 field = jet_.b * state_.coil_currents;
  if (taper) {
    Mat2 jacobian;  // jacobian(r, a) = dB_r / dp_a
    jacobian.col(0) = jet_.d1[0] * state_.coil_currents;
    jacobian.col(1) = jet_.d1[1] * state_.coil_currents;
    state_.droplet_taper +=
        lagFraction(h, settings_.shape_time_constant_s) * (wantedTaper(field, jacobian) - state_.droplet_taper);
  }
  relaxShape(field, h);
  const Footprint shape = footprint();

  // (c), (d) Magnetic pull, the wandering disturbance, the ball's reaction and the rim.
  wanderDisturbance(h);
  Vec2 force = magneticForceAt(shape, state_.coil_currents) + state_.disturbance_force;
  if (state_.object_count > 0) force += objectForces(shape);
  if (settings_.dish_wall) {
    force += wallForce(state_.droplet_position, reach(shape, state_.droplet_position.normalized()));
  }
  for (const Obstacle& obstacle : scene_.obstacles) {
    force -= dropletObstacleContact(shape, obstacle, wall_).force_on_ball;
  }

  // (e) The contact line holds back what does not exceed its pinning; then the exact drag step
  // per body axis, with the axis frozen over the sub-step.
  force = depinnedForce(force, shape);
  const Vec2 along = state_.droplet_axis;
  const Vec2 across(-along.y(), along.x());
  const double stretch = std::pow(state_.droplet_sigma, settings_.drag_anisotropy_exponent);
  const double mass = rig_.droplet.massKg() * volumeFraction();
  const DragStepCoefficients ca = dragStepCoefficients(mass, drag_ / stretch, h);
  const DragStepCoefficients cc = dragStepCoefficients(mass, drag_ * stretch, h);
  const double va = state_.droplet_velocity.dot(along);
  const double vc = state_.droplet_velocity.dot(across);
  const double fa = force.dot(along);
  const double fc = force.dot(across);
  state_.droplet_position += (ca.pv * va + ca.pf * fa) * along + (cc.pv * vc + cc.pf * fc) * across;
  state_.droplet_velocity = (ca.vv * va + ca.vf * fa) * along + (cc.vv * vc + cc.vf * fc) * across;

  // (f) The objects are over-damped: their velocities follow the forces at once.
  for (int i = 0; i < state_.object_count; ++i) {
    ObjectState& object = state_.objects[static_cast<std::size_t>(i)];
    object.velocity = objectVelocity(object_forces_[static_cast<std::size_t>(i)], static_cast<std::size_t>(i));
    object.position += h * object.velocity;
  }
  mirrorBall();
}

Vec2 Plant::objectForces(const Footprint& shape) {
  const int n = state_.object_count;
  Vec2 reaction = Vec2::Zero();
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    ObjectState& object = state_.objects[k];
    const ContactResult touch = contactForce(shape, object.position, 0.5 * scene_.objects[k].diameter_m, contact_);
    object.contact_force = touch.force_on_ball;
    reaction -= touch.force_on_ball;
    object_forces_[k] = touch.force_on_ball;
  }
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double radius = 0.5 * scene_.objects[k].diameter_m;
    for (int j = i + 1; j < n; ++j) {
      const std::size_t l = static_cast<std::size_t>(j);
      const Vec2 push = discPairContact(state_.objects[k].position - state_.objects[l].position, radius,
                                        0.5 * scene_.objects[l].diameter_m, object_contact_)
                            .force;
      object_forces_[k] += push;
      object_forces_[l] -= push;
    }
    for (const Obstacle& obstacle : scene_.obstacles) {
      object_forces_[k] += objectObstacleContact(state_.objects[k].position, radius, obstacle, obstacle_contact_).force;
    }
    if (settings_.dish_wall) object_forces_[k] += wallForce(state_.objects[k].position, radius);
    object_forces_[k] += object_weight_share_[k] * floorSlopeForce(state_.objects[k].position);
  }
  return reaction;
}

void Plant::wanderDisturbance(double h) {
  if (settings_.disturbance_force_n == 0.0) return;
  const double decay = std::exp(-h / settings_.disturbance_time_constant_s);
  const double spread = settings_.disturbance_force_n * std::sqrt(1.0 - decay * decay);
  for (int a = 0; a < 2; ++a) {
    state_.disturbance_force(a) = decay * state_.disturbance_force(a) + spread * unit_normal_(disturbance_rng_);
  }
}

double Plant::pinningForceAt(const Vec2& p, double speed_m_s) const {
  const PlantSettings& s = settings_;
  double force = s.pinning_sliding_force_n + (s.pinning_static_force_n - s.pinning_sliding_force_n) *
                                                 std::exp(-speed_m_s / s.pinning_release_speed_m_s);
  if (s.pinning_heterogeneity > 0.0) {
    double floor = 0.0;
    for (const FloorWave& wave : floor_defects_) floor += std::cos(wave.wavevector.dot(p) + wave.phase);
    floor *= std::sqrt(2.0 / static_cast<double>(kFloorWaves));
    force *= std::max(0.0, 1.0 + s.pinning_heterogeneity * floor);
  }
  return force;
}

Vec2 Plant::floorSlopeForce(const Vec2& p) const {
  if (settings_.floor_slope_force_n <= 0.0) return Vec2::Zero();
  // The height is F0 l xi(p) / weight: each component of l grad xi has unit variance, and the
  // ball is pushed down the slope, -F0 l grad xi.
  Vec2 gradient = Vec2::Zero();
  for (const FloorWave& wave : floor_height_)
    gradient -= std::sin(wave.wavevector.dot(p) + wave.phase) * wave.wavevector;
  return -(settings_.floor_slope_force_n * settings_.floor_correlation_length_m *
           std::sqrt(2.0 / static_cast<double>(kFloorWaves))) *
         gradient;
}

Vec2 Plant::depinnedForce(const Vec2& force, const Footprint& shape) const {
  if (settings_.pinning_static_force_n <= 0.0) return force;
  const double magnitude = force.norm();
  if (magnitude <= 0.0) return force;
  // Furmidge's retention force grows with the width of the contact line across the motion: a
  // droplet pushed broadside is held harder than one pushed along its long axis.
  const Vec2 across(-force.y() / magnitude, force.x() / magnitude);
  const double threshold = pinningForceAt(state_.droplet_position, state_.droplet_velocity.norm()) *
                           reach(shape, across) / rig_.droplet.footprint_radius_m;
  if (threshold <= 0.0) return force;
  return (beyondThreshold(magnitude, threshold, settings_.pinning_onset_width * threshold) / magnitude) * force;
}

Vec2 Plant::wantedTaper(const Vec2& field, const Mat2& jacobian) const {
  const double magnitude = field.norm();
  if (magnitude <= settings_.axis_hold_field_t) return Vec2::Zero();
  // grad |B| = J^T B / |B|; relative to |B| and over R0 it is how much stronger the field is on
  // the side towards the pull. A round droplet (sigma = 1: no magnetic stress) has no taper.
  const Vec2 relative_gradient = jacobian.transpose() * field / (magnitude * magnitude);
  const double sigma = deformation_.sigma(magnitude);
  Vec2 taper = settings_.taper_gain * (1.0 - 1.0 / sigma) * rig_.droplet.footprint_radius_m * relative_gradient;
  const double size = taper.norm();
  if (size > kMaxTeardropTaper) taper *= kMaxTeardropTaper / size;
  return taper;
}

void Plant::relaxShape(const Vec2& field, double h) {
  const double magnitude = field.norm();
  state_.droplet_sigma +=
      lagFraction(h, settings_.shape_time_constant_s) * (deformation_.sigma(magnitude) - state_.droplet_sigma);
  if (magnitude <= settings_.axis_hold_field_t) return;
  // Relaxing the angle by the axial difference is relaxing 2θ: the axis turns the short way
  // towards ±B and never flips by π.
  const Vec2& axis = state_.droplet_axis;
  const double angle = std::atan2(axis.y(), axis.x());
  const double wanted = std::atan2(field.y(), field.x());
  const double turned = angle + lagFraction(h, settings_.axis_time_constant_s) * axialAngleDifference(wanted, angle);
  state_.droplet_axis = Vec2(std::cos(turned), std::sin(turned));
}

Footprint Plant::footprint() const {
  return Footprint::fromSigma(state_.droplet_position, state_.droplet_axis, state_.droplet_sigma,
                              rig_.droplet.footprint_radius_m);
}

Vec2 Plant::magneticForce() const { return magneticForceAt(footprint(), state_.coil_currents); }

Vec2 Plant::magneticForceAt(const Footprint& f, const Currents& currents) const {
  if (!settings_.finite_size_force) return pointForce(f.center, currents, 1.0);
  const Vec2 across(-f.axis.y(), f.axis.x());
  Vec2 total = Vec2::Zero();
  for (const DiscNode& node : kDiscRule) {
    const Vec2 p = f.center + f.a * node.xi * f.axis + f.b * node.eta * across;
    total += pointForce(p, currents, node.weight);
  }
  return total;
}

double Plant::volumeFraction() const {
  return std::max(kMinVolumeFraction, 1.0 + settings_.volume_change_per_s * state_.t_s);
}

Vec2 Plant::pointForce(const Vec2& p, const Currents& currents, double volume_fraction) const {
  true_map_.evaluate(p, 1, jet_);
  const Vec2 field = jet_.b * currents;
  Mat2 jacobian;  // jacobian(r, a) = dB_r / dp_a
  jacobian.col(0) = jet_.d1[0] * currents;
  jacobian.col(1) = jet_.d1[1] * currents;
  // M is along B; the linear law has |M| = chi/(mu0 (1 + chi)) |B|, which k already holds, and
  // the Langevin law scales that by 3 L(x)/x so both share the initial slope.
  const double law =
      settings_.saturating_magnetisation ? langevinRatio(3.0 * field.norm() / rig_.droplet.saturation_field_t) : 1.0;
  return (volume_fraction * volumeFraction() * rig_.droplet.forceCoefficient() * settings_.force_scale * law) *
         (jacobian * field);
}

Vec2 Plant::wallForce(const Vec2& center, double extent_m) const {
  const double r = center.norm();
  // At the very centre the rim is as far away as it gets and pushes in no direction.
  if (r <= 0.0) return Vec2::Zero();
  const double gap = 0.5 * rig_.dish_diameter_m - r - extent_m;
  return -(contactNormalForce(gap, wall_) / r) * center;
}

Vec2 Plant::objectVelocity(const Vec2& force, std::size_t k) const {
  const double drag = scene_.objects[k].drag_n_s_per_m;
  const double friction = settings_.ball_friction ? object_friction_n_[k] : 0.0;
  const double magnitude = force.norm();
  if (friction <= 0.0) return force / drag;
  if (magnitude <= 0.0) return Vec2::Zero();
  const double driving = beyondThreshold(magnitude, friction, settings_.ball_friction_width * friction);
  return (driving / (magnitude * drag)) * force;
}

PlantSettings reducedPlantSettings() {
  PlantSettings s;
  s.saturating_magnetisation = false;
  s.finite_size_force = false;
  s.shape_time_constant_s = 0.0;
  s.axis_time_constant_s = 0.0;
  s.drag_anisotropy_exponent = 0.0;
  s.coil_time_constant_s = 0.0;
  s.current_quantum_a = 0.0;
  s.calibration_error = 0.0;
  s.ball_friction = false;
  s.dish_wall = false;
  s.disturbance_force_n = 0.0;
  return s;
}

TeardropOutline teardropOutline(const Footprint& footprint, const Vec2& taper, double radius_m) {
  TeardropOutline outline;
  outline.ellipse = footprint;
  outline.taper = taper;
  outline.radius_m = radius_m;
  const double size = taper.norm();
  if (size <= 0.0) return outline;
  // In the frame (x along the taper, y across it) the map is (x, y) -> (x, y (1 - size x / R0)):
  // it keeps the area, and moves the centroid of the centred ellipse by
  // -(size / R0) (E[x²], 2 E[x y]), with the moments of the uniform ellipse, Σ = (a² u uᵀ + b² w wᵀ) / 4.
  const Vec2 along = taper / size;
  const Vec2 across(-along.y(), along.x());
  const Vec2& u = footprint.axis;
  const Vec2 w(-u.y(), u.x());
  const Mat2 moments =
      0.25 * (footprint.a * footprint.a * u * u.transpose() + footprint.b * footprint.b * w * w.transpose());
  const Vec2 shift =
      -(size / radius_m) * (along.dot(moments * along) * along + 2.0 * along.dot(moments * across) * across);
  outline.ellipse.center = footprint.center - shift;
  return outline;
}

bool TeardropOutline::contains(const Vec2& p) const {
  const Vec2 q = p - ellipse.center;
  const double size = taper.norm();
  Vec2 preimage = q;
  if (size > 0.0) {
    const Vec2 along = taper / size;
    const Vec2 across(-along.y(), along.x());
    const double x = q.dot(along);
    const double width = 1.0 - size * x / radius_m;
    if (width <= 0.0) return false;
    preimage = x * along + (q.dot(across) / width) * across;
  }
  const Vec2& u = ellipse.axis;
  const double s = preimage.dot(u) / ellipse.a;
  const double t = (preimage.y() * u.x() - preimage.x() * u.y()) / ellipse.b;
  return s * s + t * t <= 1.0;
}

Estimate exactEstimate(const PlantState& state) {
  Estimate e;
  e.t_s = state.t_s;
  e.droplet_position = state.droplet_position;
  e.droplet_velocity = state.droplet_velocity;
  e.droplet_sigma = state.droplet_sigma;
  e.droplet_axis = state.droplet_axis;
  e.has_ball = state.has_ball;
  e.ball_position = state.ball_position;
  e.ball_velocity = state.ball_velocity;
  e.object_count = state.object_count;
  for (int i = 0; i < state.object_count; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    e.objects[k] = ObjectEstimate{true, false, state.objects[k].position, state.objects[k].velocity};
  }
  return e;
}

}  // namespace ferro
