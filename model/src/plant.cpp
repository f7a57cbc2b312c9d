#include "ferro/model/plant.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "ferro/model/droplet_dynamics.hpp"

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

/// Sub-steps of at most h that make up dt; the last one is shorter.
long long substepCount(double dt, double h) {
  long long n = static_cast<long long>(std::ceil(dt / h));
  // When dt is a multiple of h, dt / h may round up past the integer; that would leave a last
  // sub-step of (almost) zero length.
  if (n > 1 && static_cast<double>(n - 1) * h >= dt) --n;
  return std::max(n, 1LL);
}

[[noreturn]] void reject(const std::string& what) {
  throw std::invalid_argument("Plant: " + what);
}

void requireNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    reject(std::string(name) + " must be finite and >= 0 (got " + std::to_string(value) + ")");
  }
}

void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    reject(std::string(name) + " must be finite and > 0 (got " + std::to_string(value) + ")");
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
  for (int coil : s.disabled_coils) {
    if (coil < 0 || coil >= kNumCoils) {
      reject("settings.disabled_coils: coil index " + std::to_string(coil) +
             " outside 0.." + std::to_string(kNumCoils - 1) + " (indices are 0-based here)");
    }
  }

  requireNonNegative(rig.coils.max_current_a, "rig.coils.max_current_a");
  requirePositive(rig.droplet.massKg(), "rig droplet mass (volume_m3 * density_kg_m3)");
  requirePositive(rig.droplet.drag_n_s_per_m, "rig.droplet.drag_n_s_per_m");
  requirePositive(rig.droplet.footprint_radius_m, "rig.droplet.footprint_radius_m");
  if (s.saturating_magnetisation) {
    requirePositive(rig.droplet.saturation_field_t, "rig.droplet.saturation_field_t");
  }
  if (s.dish_wall) requirePositive(rig.dish_diameter_m, "rig.dish_diameter_m");
  if (initial.has_ball || s.dish_wall) {
    requirePositive(rig.ball.contact_smoothing_m, "rig.ball.contact_smoothing_m");
  }

  if (!initial.droplet_position.allFinite() || !initial.droplet_velocity.allFinite()) {
    reject("initial droplet position and velocity must be finite");
  }
  if (!(initial.droplet_sigma >= 1.0) || !std::isfinite(initial.droplet_sigma)) {
    reject("initial droplet_sigma must be finite and >= 1 (got " +
           std::to_string(initial.droplet_sigma) + ")");
  }
  if (!initial.droplet_axis.allFinite() || initial.droplet_axis.norm() <= 0.0) {
    reject("initial droplet_axis must be a finite, non-zero vector");
  }
  if (!initial.coil_currents.allFinite() ||
      initial.coil_currents.cwiseAbs().maxCoeff() > rig.coils.max_current_a) {
    reject("initial coil_currents must be finite and within +-rig.coils.max_current_a");
  }
  if (initial.has_ball) {
    if (!initial.ball_position.allFinite()) reject("initial ball_position must be finite");
    requirePositive(rig.ball.diameter_m, "rig.ball.diameter_m");
    requirePositive(rig.ball.drag_n_s_per_m, "rig.ball.drag_n_s_per_m");
    requireNonNegative(rig.ball.friction_n, "rig.ball.friction_n");
    requireNonNegative(rig.ball.contact_stiffness_n_per_m, "rig.ball.contact_stiffness_n_per_m");
    // The over-damped ball is stepped explicitly, which is stable only while h k / c < 2.
    const double stiffest = std::max(rig.ball.contact_stiffness_n_per_m,
                                     s.dish_wall ? s.dish_wall_stiffness_n_per_m : 0.0);
    if (s.substep_s * stiffest >= 2.0 * rig.ball.drag_n_s_per_m) {
      reject("settings.substep_s " + std::to_string(s.substep_s) +
             " s is too long for the ball: it must stay below 2 * ball drag / contact stiffness = " +
             std::to_string(2.0 * rig.ball.drag_n_s_per_m / stiffest) + " s");
    }
  }
  return s;
}

/// Keeps the disturbance's random stream apart from the calibration draws of the same seed.
constexpr std::uint64_t kDisturbanceStreamSalt = 0xD1B54A32D192ED03ULL;

/// g_i = 1 + calibration_error * N(0, 1), the same for the same seed.
Currents calibrationGains(const PlantSettings& s) {
  std::mt19937_64 generator(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Currents gains;
  for (int i = 0; i < kNumCoils; ++i) {
    gains[i] = 1.0 + s.calibration_error * normal(generator);
    if (gains[i] <= 0.0) {
      reject("settings.calibration_error " + std::to_string(s.calibration_error) +
             " is so large that coil " + std::to_string(i) + " got a non-positive strength");
    }
  }
  return gains;
}

}  // namespace

Plant::Plant(const Rig& rig, const PlantSettings& settings, const PlantState& initial)
    : rig_(rig),
      settings_(validated(rig, settings, initial)),
      true_map_(MonopoleFieldMap::fromRig(rig).withGains(calibrationGains(settings))),
      deformation_(rig.deformation),
      contact_{rig.ball.contact_stiffness_n_per_m, rig.ball.contact_smoothing_m},
      wall_{settings.dish_wall_stiffness_n_per_m, rig.ball.contact_smoothing_m},
      state_(initial),
      disturbance_rng_(settings.seed ^ kDisturbanceStreamSalt) {
  for (int coil : settings_.disabled_coils) enabled_[coil] = 0.0;
  state_.droplet_axis.normalize();
  state_.coil_currents = state_.coil_currents.cwiseProduct(enabled_);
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
  state_.coil_currents += lagFraction(h, settings_.coil_time_constant_s) *
                          (target - state_.coil_currents);

  // (b) The shape follows the field at the centre.
  true_map_.evaluate(state_.droplet_position, 0, jet_);
  relaxShape(jet_.b * state_.coil_currents, h);
  const Footprint shape = footprint();

  // (c), (d) Magnetic pull, the wandering disturbance, the ball's reaction and the rim.
  wanderDisturbance(h);
  Vec2 force = magneticForceAt(shape, state_.coil_currents) + state_.disturbance_force;
  Vec2 ball_force = Vec2::Zero();
  if (state_.has_ball) {
    const ContactResult touch =
        contactForce(shape, state_.ball_position, 0.5 * rig_.ball.diameter_m, contact_);
    state_.contact_force = touch.force_on_ball;
    force -= touch.force_on_ball;
    ball_force = touch.force_on_ball;
  }
  if (settings_.dish_wall) {
    force += wallForce(state_.droplet_position, reach(shape, state_.droplet_position.normalized()));
    if (state_.has_ball) {
      ball_force += wallForce(state_.ball_position, 0.5 * rig_.ball.diameter_m);
    }
  }

  // (e) Exact drag step per body axis, with the axis frozen over the sub-step.
  const Vec2 along = state_.droplet_axis;
  const Vec2 across(-along.y(), along.x());
  const double stretch = std::pow(state_.droplet_sigma, settings_.drag_anisotropy_exponent);
  const double mass = rig_.droplet.massKg();
  const double drag = rig_.droplet.drag_n_s_per_m;
  const DragStepCoefficients ca = dragStepCoefficients(mass, drag / stretch, h);
  const DragStepCoefficients cc = dragStepCoefficients(mass, drag * stretch, h);
  const double va = state_.droplet_velocity.dot(along);
  const double vc = state_.droplet_velocity.dot(across);
  const double fa = force.dot(along);
  const double fc = force.dot(across);
  state_.droplet_position += (ca.pv * va + ca.pf * fa) * along + (cc.pv * vc + cc.pf * fc) * across;
  state_.droplet_velocity = (ca.vv * va + ca.vf * fa) * along + (cc.vv * vc + cc.vf * fc) * across;

  // (f) The ball is over-damped: its velocity follows the force at once.
  if (state_.has_ball) {
    state_.ball_velocity = ballVelocity(ball_force);
    state_.ball_position += h * state_.ball_velocity;
  }
}

void Plant::wanderDisturbance(double h) {
  if (settings_.disturbance_force_n == 0.0) return;
  const double decay = std::exp(-h / settings_.disturbance_time_constant_s);
  const double spread = settings_.disturbance_force_n * std::sqrt(1.0 - decay * decay);
  for (int a = 0; a < 2; ++a) {
    state_.disturbance_force(a) = decay * state_.disturbance_force(a) + spread * unit_normal_(disturbance_rng_);
  }
}

void Plant::relaxShape(const Vec2& field, double h) {
  const double magnitude = field.norm();
  state_.droplet_sigma += lagFraction(h, settings_.shape_time_constant_s) *
                          (deformation_.sigma(magnitude) - state_.droplet_sigma);
  if (magnitude <= settings_.axis_hold_field_t) return;
  // Relaxing the angle by the axial difference is relaxing 2θ: the axis turns the short way
  // towards ±B and never flips by π.
  const Vec2& axis = state_.droplet_axis;
  const double angle = std::atan2(axis.y(), axis.x());
  const double wanted = std::atan2(field.y(), field.x());
  const double turned = angle + lagFraction(h, settings_.axis_time_constant_s) *
                                    axialAngleDifference(wanted, angle);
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

Vec2 Plant::pointForce(const Vec2& p, const Currents& currents, double volume_fraction) const {
  true_map_.evaluate(p, 1, jet_);
  const Vec2 field = jet_.b * currents;
  Mat2 jacobian;  // jacobian(r, a) = dB_r / dp_a
  jacobian.col(0) = jet_.d1[0] * currents;
  jacobian.col(1) = jet_.d1[1] * currents;
  // M is along B; the linear law has |M| = chi/(mu0 (1 + chi)) |B|, which k already holds, and
  // the Langevin law scales that by 3 L(x)/x so both share the initial slope.
  const double law =
      settings_.saturating_magnetisation
          ? langevinRatio(3.0 * field.norm() / rig_.droplet.saturation_field_t)
          : 1.0;
  return (volume_fraction * rig_.droplet.forceCoefficient() * law) * (jacobian * field);
}

Vec2 Plant::wallForce(const Vec2& center, double extent_m) const {
  const double r = center.norm();
  // At the very centre the rim is as far away as it gets and pushes in no direction.
  if (r <= 0.0) return Vec2::Zero();
  const double gap = 0.5 * rig_.dish_diameter_m - r - extent_m;
  return -(contactNormalForce(gap, wall_) / r) * center;
}

Vec2 Plant::ballVelocity(const Vec2& force) const {
  const double drag = rig_.ball.drag_n_s_per_m;
  const double friction = settings_.ball_friction ? rig_.ball.friction_n : 0.0;
  const double magnitude = force.norm();
  if (friction <= 0.0) return force / drag;
  if (magnitude <= 0.0) return Vec2::Zero();
  // A softplus of width w shifted to vanish at |f| = 0: a smooth max(0, |f| - F) that is
  // |f| - F above the friction, creeps only ~ w e^(-F/w) below it and leaves an untouched ball
  // exactly where it is.
  const double w = settings_.ball_friction_width * friction;
  const double driving =
      std::max(0.0, w * (softplus((magnitude - friction) / w) - softplus(-friction / w)));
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
  return e;
}

}  // namespace ferro
