#include "ferro/mpc/transport_problem.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

#include "ferro/model/deformation.hpp"
#include "ferro/model/object_contacts.hpp"

namespace ferro::mpc {
namespace {

/// Newton steps of one interval's implicit contact in a rollout, the residual it stops at [mm]
/// and the halvings its line search may take.
constexpr int kRolloutIterations = 30;
constexpr double kRolloutTolerance = 1e-11;
constexpr int kRolloutHalvings = 30;

// Local variables of interval k: x_k = (p, v, b), u_k, x_{k+1} = (p, v, b).
constexpr int kP = 0;
constexpr int kV = 2;
constexpr int kB = 4;
constexpr int kU = 6;
constexpr int kP1 = 11;
constexpr int kV1 = 13;
constexpr int kB1 = 15;

/// A clearance term further than this many widths beyond its margin is left out: it is below
/// e^-40 ≈ 4e-18 of w s², and its derivatives as small, under the rounding of any cost it adds
/// to; so only the objects near the droplet or the ball cost derivative work.
constexpr double kClearanceCutoff = 20.0;

/// w s² softplus(u)² at u = (margin - gap) / s, and its first and second derivatives in the
/// gap [mm].
struct Barrier {
  double value = 0.0;
  double d1 = 0.0;
  double d2 = 0.0;
};

Barrier clearanceBarrier(double u, double width_mm, double weight) {
  const double excess = softplus(u), slope = softplusSlope(u);
  Barrier b;
  b.value = weight * width_mm * width_mm * excess * excess;
  // du / dgap = -1 / s.
  b.d1 = -2.0 * weight * width_mm * excess * slope;
  b.d2 = 2.0 * weight * (slope * slope + excess * slope * (1.0 - slope));
  return b;
}

}  // namespace

TransportProblem::TransportProblem(const Rig& rig, const FieldMap& map, const std::vector<double>& steps_s,
                                   const TransportNmpcSettings& settings, double push_sigma,
                                   const std::vector<Obstacle>& obstacles)
    : ShootingProblem(rig, map, steps_s, kNx, settings.weights.power_per_w, settings.weights.current_rate_per_a2,
                      "TransportProblem"),
      contact_(rig.deformation, rig.droplet.footprint_radius_m, 0.5 * rig.ball.diameter_m,
               ContactSettings{rig.ball.contact_stiffness_n_per_m, settings.contact_smoothing_m > 0.0
                                                                       ? settings.contact_smoothing_m
                                                                       : rig.ball.contact_smoothing_m}),
      weights_(settings.weights),
      pushed_radius_m_(0.5 * rig.ball.diameter_m),
      obstacles_(obstacles) {
  if (!(rig.ball.drag_n_s_per_m > 0.0)) throw std::invalid_argument("TransportProblem: the ball's drag must be > 0");
  for (int k = 0; k < intervals(); ++k) ball_mobility_.push_back(stepLength(k) / rig.ball.drag_n_s_per_m);
  if (!(settings.contact_gap_width_m > 0.0))
    throw std::invalid_argument("TransportProblem: contact_gap_width must be > 0");
  gap_target_mm_ = settings.contact_gap_m * kMmPerM;
  gap_width_mm_ = settings.contact_gap_width_m * kMmPerM;
  push_field_mt_ = DeformationLaw(rig.deformation).fieldForSigma(push_sigma) * kMtPerT;
  references_.resize(static_cast<size_t>(intervals() + 1));
  if (!(settings.droplet_clearance_m >= 0.0) || !(settings.ball_clearance_m >= 0.0)) {
    throw std::invalid_argument("TransportProblem: the clearance margins must be >= 0");
  }
  if (!(settings.clearance_width_m > 0.0)) throw std::invalid_argument("TransportProblem: clearance_width must be > 0");
  droplet_clearance_mm_ = settings.droplet_clearance_m * kMmPerM;
  ball_clearance_mm_ = settings.ball_clearance_m * kMmPerM;
  clearance_width_mm_ = settings.clearance_width_m * kMmPerM;
}

void TransportProblem::setPushedObject(double radius_m, double drag_n_s_per_m) {
  if (!(radius_m > 0.0) || !std::isfinite(radius_m) || !(drag_n_s_per_m > 0.0) || !std::isfinite(drag_n_s_per_m)) {
    throw std::invalid_argument("TransportProblem: the pushed object's radius and drag must be finite and > 0");
  }
  pushed_radius_m_ = radius_m;
  for (int k = 0; k < intervals(); ++k) ball_mobility_[static_cast<size_t>(k)] = stepLength(k) / drag_n_s_per_m;
  ++clearance_version_;
}

void TransportProblem::clearOtherObjects() {
  other_count_ = 0;
  ++clearance_version_;
}

void TransportProblem::addOtherObject(const Vec2& center_m, double radius_m) {
  if (other_count_ >= static_cast<int>(others_.size())) {
    throw std::invalid_argument("TransportProblem: more other objects than a scene holds");
  }
  others_[static_cast<size_t>(other_count_++)] = Disc{center_m, radius_m};
  ++clearance_version_;
}

struct TransportProblem::Data final : ShootingData {
  /// Interval k's clearance: its cost before the time weight, and the cost's derivatives in the
  /// footprint's inputs w = (p_{k+1} [m], B_k [T]) and in the ball b_{k+1} [mm].
  struct Clearance {
    double cost = 0.0;
    FieldContactGradient footprint_gradient = FieldContactGradient::Zero();
    FieldContactHessian footprint_hessian = FieldContactHessian::Zero();
    Vec2 ball_gradient = Vec2::Zero();
    Mat2 ball_hessian = Mat2::Zero();
    /// What it was computed from: its inputs, the problem's clearance parameters
    /// (TransportProblem::clearance_version_) and the order (0: the cost; 2: its derivatives
    /// too, which the dual numbers give together). Ipopt asks for the gradient and then the
    /// Hessian at the same point, which the base evaluates afresh for the actuation's second
    /// derivatives; the clearance needs nothing new then.
    Vec2 droplet_m = Vec2::Zero();
    Vec2 field_t = Vec2::Zero();
    Vec2 ball_m = Vec2::Zero();
    long version = -1;
    int order = -1;
  };

  Data(int intervals, int variables)
      : ShootingData(intervals, variables),
        contact(static_cast<size_t>(intervals)),
        clearance(static_cast<size_t>(intervals)) {}
  std::vector<FieldContactJet> contact;
  std::vector<Clearance> clearance;
};

std::unique_ptr<ShootingData> TransportProblem::createData() const {
  return std::make_unique<Data>(intervals(), variableCount());
}

int TransportProblem::jacobianNonZeros() const { return kNx * (kLocal - kNx) + kNx * kLocal * (intervals() - 1); }

int TransportProblem::hessianNonZeros() const {
  const int u_block = kNu * (kNu + 1) / 2;
  const int own_block = (kNx + kNu) * (kNx + kNu + 1) / 2;
  const int terminal = kNx * (kNx + 1) / 2;
  return u_block + kNx * kNu + (own_block + kNx * (kNx + kNu) + kNu) * (intervals() - 1) + terminal;
}

void TransportProblem::setInitialState(const Vec2& droplet_m, const Vec2& velocity_m_s, const Vec2& ball_m) {
  setInitialDroplet(droplet_m, velocity_m_s);
  initial_ball_mm_ = ball_m * kMmPerM;
}

Vec2 TransportProblem::ballMm(const double* z, int k) const {
  return k == 0 ? initial_ball_mm_ : Vec2(Eigen::Map<const Vec2>(z + stateIndex(k) + 4));
}

void TransportProblem::evaluateStage(ShootingData& data, const double* z, int k, int order) const {
  Data& d = static_cast<Data&>(data);
  const auto i = static_cast<size_t>(k);
  contact_.evaluate((ballMm(z, k + 1) - positionMm(z, k + 1)) * kMPerMm, d.actuation[i].b, pushed_radius_m_, order,
                    d.contact[i]);
  if (hasClearance()) evaluateClearance(d, z, k, order);
}

void TransportProblem::evaluateClearance(Data& data, const double* z, int k, int order) const {
  Data::Clearance& c = data.clearance[static_cast<size_t>(k)];
  const Vec2 droplet_m = positionMm(z, k + 1) * kMPerMm;
  const Vec2& field = data.actuation[static_cast<size_t>(k)].b;
  const Vec2 ball_m = ballMm(z, k + 1) * kMPerMm;
  if (c.order >= order && c.version == clearance_version_ && c.droplet_m == droplet_m && c.field_t == field &&
      c.ball_m == ball_m) {
    return;
  }
  c = Data::Clearance{};
  c.droplet_m = droplet_m;
  c.field_t = field;
  c.ball_m = ball_m;
  c.version = clearance_version_;
  c.order = order >= 1 ? 2 : 0;
  const double s = clearance_width_mm_;
  FootprintGapJet jet;
  // (a) The droplet's footprint of B_k at p_{k+1}, the one that pushes the ball.
  const auto footprint = [&](const Vec2& from, const Vec2& to, double radius_m) {
    contact_.capsuleGap(droplet_m, field, from, to, radius_m, 0, jet);
    const double u = (droplet_clearance_mm_ - jet.gap_m * kMmPerM) / s;
    if (u < -kClearanceCutoff) return;
    const Barrier b = clearanceBarrier(u, s, weights_.droplet_clearance_per_mm2);
    c.cost += b.value;
    if (order < 1) return;
    contact_.capsuleGap(droplet_m, field, from, to, radius_m, 2, jet);
    c.footprint_gradient += b.d1 * kMmPerM * jet.gradient;
    c.footprint_hessian +=
        b.d2 * kMmPerM * kMmPerM * jet.gradient.transpose() * jet.gradient + b.d1 * kMmPerM * jet.hessian;
  };
  // (b) The pushed ball at b_{k+1}: gap [mm] over b [mm] has the metre gradient, and a thousandth
  // of its curvature.
  const auto ball = [&](const Vec2& from, const Vec2& to, double radius_m) {
    const DiscGapJet g = discCapsuleGap(ball_m, pushed_radius_m_, from, to, radius_m);
    const double u = (ball_clearance_mm_ - g.gap_m * kMmPerM) / s;
    if (u < -kClearanceCutoff) return;
    const Barrier b = clearanceBarrier(u, s, weights_.ball_clearance_per_mm2);
    c.cost += b.value;
    c.ball_gradient += b.d1 * g.gradient;
    c.ball_hessian += b.d2 * g.gradient * g.gradient.transpose() + b.d1 * kMPerMm * g.hessian;
  };
  for (int j = 0; j < other_count_; ++j) {
    const Disc& o = others_[static_cast<size_t>(j)];
    footprint(o.center_m, o.center_m, o.radius_m);
    ball(o.center_m, o.center_m, o.radius_m);
  }
  for (const Obstacle& o : obstacles_) {
    footprint(o.from, o.to, o.radius_m);
    ball(o.from, o.to, o.radius_m);
  }
}

void TransportProblem::evaluateConstraints(const ShootingData& data, const double* z, double* c) const {
  const Data& d = static_cast<const Data&>(data);
  for (int k = 0; k < intervals(); ++k) {
    const auto i = static_cast<size_t>(k);
    const Vec2 contact = d.contact[i].force;
    Vec2 p_next, v_next;
    dragStep(k, positionMm(z, k), velocityMmS(z, k), d.actuation[i].force + disturbance() - contact, p_next, v_next);
    Eigen::Map<Vec2>(c + kNx * k) = positionMm(z, k + 1) - p_next;
    Eigen::Map<Vec2>(c + kNx * k + 2) = velocityMmS(z, k + 1) - v_next;
    Eigen::Map<Vec2>(c + kNx * k + 4) = ballMm(z, k + 1) - (ballMm(z, k) + ball_mobility_[i] * kMmPerM * contact);
  }
}

TransportProblem::LocalJacobian TransportProblem::localJacobian(const Data& data, int k) const {
  const ActuationData& a = data.actuation[static_cast<size_t>(k)];
  const FieldContactJet& c = data.contact[static_cast<size_t>(k)];
  const DragStepCoefficients& cf = grid().drag(k);
  const Mat2 jq = c.jacobian.leftCols<2>();
  const Mat2 jb = c.jacobian.rightCols<2>();
  // Contact force [N] per local variable: through B = B(p_k, u_k) and q = (b_{k+1} - p_{k+1}) / 1000.
  const Mat2x5 contact_du = jb * a.jet.b;
  const Mat2 contact_dp = jb * a.jb * kMPerMm;
  const Mat2 contact_dq = jq * kMPerMm;
  // Net force on the droplet F = F_mag + d - Fc.
  const Mat2x5 force_du = a.df_di - contact_du;
  const Mat2 force_dp = a.df_dp * kMPerMm - contact_dp;
  const Mat2 identity = Mat2::Identity();
  const double pf = cf.pf * kMmPerM, vf = cf.vf * kMmPerM;
  const double mobility = ball_mobility_[static_cast<size_t>(k)] * kMmPerM;

  LocalJacobian j = LocalJacobian::Zero();
  j.block<2, 2>(0, kP) = -identity - pf * force_dp;
  j.block<2, 2>(0, kV) = -cf.pv * identity;
  j.block<2, kNu>(0, kU) = -pf * force_du;
  j.block<2, 2>(0, kP1) = identity - pf * contact_dq;
  j.block<2, 2>(0, kB1) = pf * contact_dq;

  j.block<2, 2>(2, kP) = -vf * force_dp;
  j.block<2, 2>(2, kV) = -cf.vv * identity;
  j.block<2, kNu>(2, kU) = -vf * force_du;
  j.block<2, 2>(2, kP1) = -vf * contact_dq;
  j.block<2, 2>(2, kV1) = identity;
  j.block<2, 2>(2, kB1) = vf * contact_dq;

  j.block<2, 2>(4, kP) = -mobility * contact_dp;
  j.block<2, 2>(4, kB) = -identity;
  j.block<2, kNu>(4, kU) = -mobility * contact_du;
  j.block<2, 2>(4, kP1) = mobility * contact_dq;
  j.block<2, 2>(4, kB1) = identity - mobility * contact_dq;
  return j;
}

double TransportProblem::fieldCost(const Data& data, int k, Vec2* grad_beta, Mat2* hess_beta) const {
  const Vec2 beta = data.actuation[static_cast<size_t>(k)].b * kMtPerT;
  const Vec2& tangent = reference(k + 1).push_direction;
  const double target2 = push_field_mt_ * push_field_mt_;
  const double excess = beta.squaredNorm() - target2;
  const double along = beta.dot(tangent);
  const double qm = weights_.field_magnitude_per_mt2 / (4.0 * target2);
  const double qa = weights_.axis_across_path / target2;
  if (grad_beta != nullptr) *grad_beta = 4.0 * qm * excess * beta + 2.0 * qa * along * tangent;
  if (hess_beta != nullptr) {
    *hess_beta = 4.0 * qm * (2.0 * beta * beta.transpose() + excess * Mat2::Identity()) +
                 2.0 * qa * tangent * tangent.transpose();
  }
  return qm * excess * excess + qa * along * along;
}

double TransportProblem::gapCost(const Data& data, int k, double* d1, double* d2) const {
  const double gap = data.contact[static_cast<size_t>(k)].gap_m * kMmPerM;
  const double w = gap_width_mm_;
  const double u = (gap - gap_target_mm_) / w;
  const double excess = softplus(u), slope = softplusSlope(u);
  if (d1 != nullptr) *d1 = 2.0 * gap_weight_ * w * excess * slope;
  if (d2 != nullptr) *d2 = 2.0 * gap_weight_ * (slope * slope + excess * slope * (1.0 - slope));
  return gap_weight_ * w * w * excess * excess;
}

Eigen::Matrix<double, kFieldContactInputs, TransportProblem::kLocal> TransportProblem::contactInputJacobian(
    const Data& data, int k) const {
  const ActuationData& a = data.actuation[static_cast<size_t>(k)];
  Eigen::Matrix<double, kFieldContactInputs, kLocal> d = Eigen::Matrix<double, kFieldContactInputs, kLocal>::Zero();
  d.block<2, 2>(0, kP1) = -kMPerMm * Mat2::Identity();
  d.block<2, 2>(0, kB1) = kMPerMm * Mat2::Identity();
  d.block<2, kNu>(2, kU) = a.jet.b;
  d.block<2, 2>(2, kP) = kMPerMm * a.jb;
  return d;
}

Eigen::Matrix<double, kFieldContactInputs, TransportProblem::kLocal> TransportProblem::footprintInputJacobian(
    const Data& data, int k) const {
  const ActuationData& a = data.actuation[static_cast<size_t>(k)];
  Eigen::Matrix<double, kFieldContactInputs, kLocal> d = Eigen::Matrix<double, kFieldContactInputs, kLocal>::Zero();
  d.block<2, 2>(0, kP1) = kMPerMm * Mat2::Identity();
  d.block<2, kNu>(2, kU) = a.jet.b;
  d.block<2, 2>(2, kP) = kMPerMm * a.jb;
  return d;
}

Mat2 TransportProblem::ballWeight(int k) const {
  Mat2 w = nodeWeight(k) * reference(k).ball_weight;
  if (k == intervals()) w += terminal_ball_weight_;
  return w;
}

void TransportProblem::stepInterval(Data& data, double* z, int k) const {
  ActuationData& a = data.actuation[0];
  FieldContactJet& jet = data.contact[0];
  const DragStepCoefficients& cf = grid().drag(k);
  const Vec2 p = positionMm(z, k), v = velocityMmS(z, k), b = ballMm(z, k);
  actuation().evaluate(p * kMPerMm, Eigen::Map<const Currents>(z + controlIndex(k)), 0, a);
  const Vec2 field = a.b;
  const Vec2 pushed = p + cf.pv * v + cf.pf * kMmPerM * (a.force + disturbance());
  const double pf = cf.pf * kMmPerM;
  const double mobility = ball_mobility_[static_cast<size_t>(k)] * kMmPerM;
  // Unknowns y = (p_{k+1}, b_{k+1}) [mm]: R(y) = 0 is the implicit step, from the step without
  // the contact.
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  const auto residualAt = [&](const Vec4& y, int order, Vec4& r) {
    contact_.evaluate((y.tail<2>() - y.head<2>()) * kMPerMm, field, order, jet);
    r.head<2>() = y.head<2>() - (pushed - pf * jet.force);
    r.tail<2>() = y.tail<2>() - (b + mobility * jet.force);
  };
  Vec4 y;
  y << pushed, b;
  Vec4 r;
  residualAt(y, 1, r);
  for (int iteration = 0; iteration < kRolloutIterations && r.lpNorm<Eigen::Infinity>() > kRolloutTolerance;
       ++iteration) {
    // d Fc / d (b_{k+1} - p_{k+1}) per mm.
    const Mat2 jq = jet.jacobian.leftCols<2>() * kMPerMm;
    Eigen::Matrix4d jacobian;
    jacobian.block<2, 2>(0, 0) = Mat2::Identity() - pf * jq;
    jacobian.block<2, 2>(0, 2) = pf * jq;
    jacobian.block<2, 2>(2, 0) = mobility * jq;
    jacobian.block<2, 2>(2, 2) = Mat2::Identity() - mobility * jq;
    const Vec4 step = jacobian.partialPivLu().solve(-r);
    double fraction = 1.0;
    Vec4 trial = y + step, trial_r;
    residualAt(trial, 0, trial_r);
    for (int halving = 0; halving < kRolloutHalvings && !(trial_r.norm() < r.norm()); ++halving) {
      fraction *= 0.5;
      trial = y + fraction * step;
      residualAt(trial, 0, trial_r);
    }
    y = trial;
    residualAt(y, 1, r);
  }
  residualAt(y, 0, r);
  const Vec2 force = a.force + disturbance() - jet.force;
  const int i = stateIndex(k + 1);
  Eigen::Map<Vec2>(z + i) = y.head<2>();
  Eigen::Map<Vec2>(z + i + 2) = cf.vv * v + cf.vf * kMmPerM * force;
  Eigen::Map<Vec2>(z + i + 4) = y.tail<2>();
}

void TransportProblem::rollout(ShootingData& data, double* z) const {
  for (int k = 0; k < intervals(); ++k) stepInterval(static_cast<Data&>(data), z, k);
}

double TransportProblem::nodeCost(const ShootingData&, const double* z) const {
  double cost = 0.0;
  for (int k = 1; k <= intervals(); ++k) {
    const TransportNodeReference& ref = reference(k);
    const Vec2 ball_error = ballMm(z, k) - ref.ball_mm;
    cost += ball_error.dot(ballWeight(k) * ball_error);
    cost += nodeWeight(k) * (ref.droplet_weight * (positionMm(z, k) - ref.droplet_mm).squaredNorm() +
                             ref.velocity_weight * (velocityMmS(z, k) - ref.droplet_velocity_mm_s).squaredNorm());
  }
  return cost;
}

void TransportProblem::addStageCost(const ShootingData& data, int k, double& stage) const {
  const Data& d = static_cast<const Data&>(data);
  stage += fieldCost(d, k, nullptr, nullptr);
  if (gap_weight_ > 0.0) stage += gapCost(d, k, nullptr, nullptr);
  if (hasClearance()) stage += d.clearance[static_cast<size_t>(k)].cost;
}

void TransportProblem::addNodeGradient(const ShootingData&, const double* z, double* gradient) const {
  for (int k = 1; k <= intervals(); ++k) {
    const TransportNodeReference& ref = reference(k);
    const int i = stateIndex(k);
    Eigen::Map<Vec2>(gradient + i) += 2.0 * nodeWeight(k) * ref.droplet_weight * (positionMm(z, k) - ref.droplet_mm);
    Eigen::Map<Vec2>(gradient + i + 2) +=
        2.0 * nodeWeight(k) * ref.velocity_weight * (velocityMmS(z, k) - ref.droplet_velocity_mm_s);
    Eigen::Map<Vec2>(gradient + i + 4) += 2.0 * ballWeight(k) * (ballMm(z, k) - ref.ball_mm);
  }
}

void TransportProblem::addStageGradient(const ShootingData& data, int k, double* gradient) const {
  const Data& d = static_cast<const Data&>(data);
  Vec2 g_beta;
  fieldCost(d, k, &g_beta, nullptr);
  addFieldCostGradient(d.actuation[static_cast<size_t>(k)], k, g_beta, gradient);
  if (gap_weight_ > 0.0) {
    double d1 = 0.0;
    gapCost(d, k, &d1, nullptr);
    const LocalVector local = intervalWeight(k) * d1 * kMmPerM *
                              (d.contact[static_cast<size_t>(k)].gap_gradient * contactInputJacobian(d, k)).transpose();
    for (int i = firstLocal(k); i < kLocal; ++i) gradient[stateIndex(k) + i] += local(i);
  }
  if (hasClearance()) {
    const Data::Clearance& c = d.clearance[static_cast<size_t>(k)];
    LocalVector local = (c.footprint_gradient * footprintInputJacobian(d, k)).transpose();
    local.segment<2>(kB1) += c.ball_gradient;
    local *= intervalWeight(k);
    for (int i = firstLocal(k); i < kLocal; ++i) gradient[stateIndex(k) + i] += local(i);
  }
}

void TransportProblem::jacobianStructure(int* rows, int* cols) const {
  for (int k = 0; k < intervals(); ++k) {
    for (int j = 0; j < kNx; ++j) {
      for (int i = firstLocal(k); i < kLocal; ++i) {
        *rows++ = kNx * k + j;
        *cols++ = stateIndex(k) + i;
      }
    }
  }
}

void TransportProblem::evaluateJacobian(const ShootingData& data, double* values) const {
  const Data& d = static_cast<const Data&>(data);
  for (int k = 0; k < intervals(); ++k) {
    const LocalJacobian j = localJacobian(d, k);
    for (int r = 0; r < kNx; ++r) {
      for (int i = firstLocal(k); i < kLocal; ++i) *values++ = j(r, i);
    }
  }
}

void TransportProblem::hessianStructure(int* rows, int* cols) const {
  for (int k = 0; k < intervals(); ++k) {
    // Own block over (x_k, u_k) (only u_0 for k = 0), lower triangle.
    const int first = firstLocal(k);
    for (int i = first; i < kP1; ++i) {
      for (int j = first; j <= i; ++j) {
        *rows++ = stateIndex(k) + i;
        *cols++ = stateIndex(k) + j;
      }
    }
    // x_{k+1} against (x_k, u_k).
    for (int i = kP1; i < kLocal; ++i) {
      for (int j = first; j < kP1; ++j) {
        *rows++ = stateIndex(k) + i;
        *cols++ = stateIndex(k) + j;
      }
    }
    // The rate cost couples u_k and u_{k-1}.
    if (k > 0) {
      for (int i = 0; i < kNu; ++i) {
        *rows++ = controlIndex(k) + i;
        *cols++ = controlIndex(k - 1) + i;
      }
    }
  }
  for (int i = 0; i < kNx; ++i) {
    for (int j = 0; j <= i; ++j) {
      *rows++ = stateIndex(intervals()) + i;
      *cols++ = stateIndex(intervals()) + j;
    }
  }
}

void TransportProblem::evaluateHessian(const ShootingData& data, double sigma, const double* lambda,
                                       double* values) const {
  const Data& td = static_cast<const Data&>(data);
  // The (x_{k+1}, x_{k+1}) part of interval k belongs to the next own block (or the terminal one).
  Eigen::Matrix<double, kNx, kNx> carry = Eigen::Matrix<double, kNx, kNx>::Zero();
  for (int k = 0; k < intervals(); ++k) {
    const ActuationData& a = td.actuation[static_cast<size_t>(k)];
    const FieldContactJet& c = td.contact[static_cast<size_t>(k)];
    // The couplings of p_k and u_k go into the lower triangle only: all that is written out.
    LocalMatrix h = LocalMatrix::Zero();
    auto uu = h.block<kNu, kNu>(kU, kU);
    auto up = h.block<kNu, 2>(kU, kP);
    auto pp = h.block<2, 2>(kP, kP);

    // Node k's cost (k >= 1) and the carry from interval k - 1.
    if (k > 0) {
      const TransportNodeReference& ref = reference(k);
      h.block<kNx, kNx>(0, 0) += carry;
      pp.diagonal().array() += sigma * 2.0 * nodeWeight(k) * ref.droplet_weight;
      h.block<2, 2>(kV, kV).diagonal().array() += sigma * 2.0 * nodeWeight(k) * ref.velocity_weight;
      h.block<2, 2>(kB, kB) += sigma * 2.0 * ballWeight(k);
    }

    // Stage costs: power, rate, field magnitude.
    uu.diagonal().array() += controlCurvature(k, sigma);
    Vec2 g_beta;
    Mat2 h_beta;
    fieldCost(td, k, &g_beta, &h_beta);
    addFieldCostCurvature(a, g_beta, h_beta, sigma * intervalWeight(k), uu, up, pp);

    // Dynamics: Σ λ ∇²c = Σ_r (-m_r ∇²F_mag,r + (m_r - e_r) ∇²Fc_r) with m_r the droplet's
    // multipliers through pf and vf and e_r the ball's through h / c_ball.
    const double* l = lambda + kNx * k;
    const double mobility = ball_mobility_[static_cast<size_t>(k)] * kMmPerM;
    const Vec2 m = forceMultipliers(k, lambda);
    const Vec2 contact_factor(m(0) - mobility * l[4], m(1) - mobility * l[5]);
    addForceCurvature(a, m, uu, up, pp);
    // Fc(w), w = (q, B): its local Jacobian D and the curvature of B(p_k, u_k).
    const Eigen::Matrix<double, kFieldContactInputs, kLocal> d = contactInputJacobian(td, k);
    FieldContactHessian weighted = contact_factor(0) * c.hessian[0] + contact_factor(1) * c.hessian[1];
    // Σ_r factor_r dFc_r/dB_s ∇²B_s, and the contact-gap cost's share of the same curvature.
    Vec2 field_weight = c.jacobian.rightCols<2>().transpose() * contact_factor;
    if (gap_weight_ > 0.0) {
      double d1 = 0.0, d2 = 0.0;
      gapCost(td, k, &d1, &d2);
      const double scale = sigma * intervalWeight(k);
      const LocalVector grad_gap = kMmPerM * (c.gap_gradient * d).transpose();
      h += scale * d2 * grad_gap * grad_gap.transpose();
      weighted += scale * d1 * kMmPerM * c.gap_hessian;
      field_weight += scale * d1 * kMmPerM * c.gap_gradient.tail<2>().transpose();
    }
    if (hasClearance()) {
      const Data::Clearance& cl = td.clearance[static_cast<size_t>(k)];
      const double scale = sigma * intervalWeight(k);
      const Eigen::Matrix<double, kFieldContactInputs, kLocal> df = footprintInputJacobian(td, k);
      h += scale * df.transpose() * cl.footprint_hessian * df;
      h.block<2, 2>(kB1, kB1) += scale * cl.ball_hessian;
      field_weight += scale * cl.footprint_gradient.tail<2>().transpose();
    }
    h += d.transpose() * weighted * d;
    for (int sidx = 0; sidx < 2; ++sidx) {
      Mat2x5 b_pu;  // (p_c, u_i) of d²B_s
      for (int col = 0; col < 2; ++col) b_pu.row(col) = kMPerMm * a.jet.d1[static_cast<size_t>(col)].row(sidx);
      up += field_weight(sidx) * b_pu.transpose();
      pp += field_weight(sidx) * kMPerMm * kMPerMm * a.d2b_dp2[static_cast<size_t>(sidx)];
    }

    const int first = firstLocal(k);
    for (int i = first; i < kP1; ++i) {
      for (int j = first; j <= i; ++j) *values++ = h(i, j);
    }
    for (int i = kP1; i < kLocal; ++i) {
      for (int j = first; j < kP1; ++j) *values++ = h(i, j);
    }
    if (k > 0) {
      for (int i = 0; i < kNu; ++i) *values++ = rateCoupling(sigma);
    }
    carry = h.block<kNx, kNx>(kP1, kP1);
  }
  // Node N and the terminal cost.
  const TransportNodeReference& ref = reference(intervals());
  carry.block<2, 2>(0, 0).diagonal().array() += sigma * 2.0 * nodeWeight(intervals()) * ref.droplet_weight;
  carry.block<2, 2>(2, 2).diagonal().array() += sigma * 2.0 * nodeWeight(intervals()) * ref.velocity_weight;
  carry.block<2, 2>(4, 4) += sigma * 2.0 * ballWeight(intervals());
  for (int i = 0; i < kNx; ++i) {
    for (int j = 0; j <= i; ++j) *values++ = carry(i, j);
  }
}

}  // namespace ferro::mpc
