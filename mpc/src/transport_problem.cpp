#include "ferro/mpc/transport_problem.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include <Eigen/LU>

#include "ferro/model/deformation.hpp"

namespace ferro::mpc {
namespace {

constexpr double kMmPerM = 1e3;
constexpr double kMPerMm = 1e-3;
constexpr double kMtPerT = 1e3;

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

}  // namespace

TransportProblem::TransportProblem(const Rig& rig, const FieldMap& map, const std::vector<double>& steps_s,
                                   const TransportNmpcSettings& settings, double push_sigma)
    : actuation_(map, rig.droplet.forceCoefficient()),
      contact_(rig.deformation, rig.droplet.footprint_radius_m, 0.5 * rig.ball.diameter_m,
               ContactSettings{rig.ball.contact_stiffness_n_per_m, settings.contact_smoothing_m > 0.0
                                                                       ? settings.contact_smoothing_m
                                                                       : rig.ball.contact_smoothing_m}),
      weights_(settings.weights),
      grid_(rig, steps_s, "TransportProblem"),
      limit_(rig.coils.max_current_a),
      resistance_ohm_(rig.coils.resistance_ohm) {
  if (!(rig.ball.drag_n_s_per_m > 0.0)) throw std::invalid_argument("TransportProblem: the ball's drag must be > 0");
  for (int k = 0; k < intervals(); ++k) ball_mobility_.push_back(grid_.step(k) / rig.ball.drag_n_s_per_m);
  if (!(settings.contact_gap_width_m > 0.0)) throw std::invalid_argument("TransportProblem: contact_gap_width must be > 0");
  gap_target_mm_ = settings.contact_gap_m * kMmPerM;
  gap_width_mm_ = settings.contact_gap_width_m * kMmPerM;
  push_field_mt_ = DeformationLaw(rig.deformation).fieldForSigma(push_sigma) * kMtPerT;
  references_.resize(static_cast<size_t>(intervals() + 1));
  stage_.resize(static_cast<size_t>(intervals()));
  cached_z_.assign(static_cast<size_t>(variableCount()), 0.0);
}

int TransportProblem::jacobianNonZeros() const { return kNx * (kLocal - kNx) + kNx * kLocal * (intervals() - 1); }

int TransportProblem::hessianNonZeros() const {
  const int u_block = kNu * (kNu + 1) / 2;
  const int own_block = (kNx + kNu) * (kNx + kNu + 1) / 2;
  const int terminal = kNx * (kNx + 1) / 2;
  return u_block + kNx * kNu + (own_block + kNx * (kNx + kNu) + kNu) * (intervals() - 1) + terminal;
}

void TransportProblem::setInitialState(const Vec2& droplet_m, const Vec2& velocity_m_s, const Vec2& ball_m) {
  initial_position_mm_ = droplet_m * kMmPerM;
  initial_velocity_mm_s_ = velocity_m_s * kMmPerM;
  initial_ball_mm_ = ball_m * kMmPerM;
}

Vec2 TransportProblem::positionMm(const double* z, int k) const {
  return k == 0 ? initial_position_mm_ : Vec2(Eigen::Map<const Vec2>(z + stateIndex(k)));
}

Vec2 TransportProblem::velocityMmS(const double* z, int k) const {
  return k == 0 ? initial_velocity_mm_s_ : Vec2(Eigen::Map<const Vec2>(z + stateIndex(k) + 2));
}

Vec2 TransportProblem::ballMm(const double* z, int k) const {
  return k == 0 ? initial_ball_mm_ : Vec2(Eigen::Map<const Vec2>(z + stateIndex(k) + 4));
}

void TransportProblem::evaluate(const double* z, int order) {
  const size_t bytes = sizeof(double) * static_cast<size_t>(variableCount());
  if (cached_order_ >= order && std::memcmp(z, cached_z_.data(), bytes) == 0) return;
  for (int k = 0; k < intervals(); ++k) {
    Stage& s = stage_[static_cast<size_t>(k)];
    const Currents u = Eigen::Map<const Currents>(z + controlIndex(k));
    actuation_.evaluate(positionMm(z, k) * kMPerMm, u, order, s.actuation);
    contact_.evaluate((ballMm(z, k + 1) - positionMm(z, k + 1)) * kMPerMm, s.actuation.b, order, s.contact);
  }
  std::memcpy(cached_z_.data(), z, bytes);
  cached_order_ = order;
}

Eigen::Matrix<double, TransportProblem::kNx, 1> TransportProblem::residual(const double* z, int k) const {
  const Stage& s = stage_[static_cast<size_t>(k)];
  const DragStepCoefficients& cf = grid_.drag(k);
  const Vec2 contact = s.contact.force;
  const Vec2 force = s.actuation.force + disturbance_n_ - contact;
  const Vec2 p = positionMm(z, k), v = velocityMmS(z, k);
  Eigen::Matrix<double, kNx, 1> r;
  r.segment<2>(0) = positionMm(z, k + 1) - (p + cf.pv * v + cf.pf * kMmPerM * force);
  r.segment<2>(2) = velocityMmS(z, k + 1) - (cf.vv * v + cf.vf * kMmPerM * force);
  r.segment<2>(4) = ballMm(z, k + 1) - (ballMm(z, k) + ball_mobility_[static_cast<size_t>(k)] * kMmPerM * contact);
  return r;
}

TransportProblem::LocalJacobian TransportProblem::localJacobian(int k) const {
  const Stage& s = stage_[static_cast<size_t>(k)];
  const ActuationData& a = s.actuation;
  const DragStepCoefficients& cf = grid_.drag(k);
  const Mat2 jq = s.contact.jacobian.leftCols<2>();
  const Mat2 jb = s.contact.jacobian.rightCols<2>();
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

double TransportProblem::fieldCost(int k, Vec2* grad_beta, Mat2* hess_beta) const {
  const Vec2 beta = stage_[static_cast<size_t>(k)].actuation.b * kMtPerT;
  const Vec2& tangent = reference(k + 1).path_tangent;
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

double TransportProblem::gapCost(int k, double* d1, double* d2) const {
  const double gap = stage_[static_cast<size_t>(k)].contact.gap_m * kMmPerM;
  const double w = gap_width_mm_;
  const double u = (gap - gap_target_mm_) / w;
  const double excess = softplus(u), slope = softplusSlope(u);
  if (d1 != nullptr) *d1 = 2.0 * gap_weight_ * w * excess * slope;
  if (d2 != nullptr) *d2 = 2.0 * gap_weight_ * (slope * slope + excess * slope * (1.0 - slope));
  return gap_weight_ * w * w * excess * excess;
}

Eigen::Matrix<double, kFieldContactInputs, TransportProblem::kLocal> TransportProblem::contactInputJacobian(int k) const {
  const ActuationData& a = stage_[static_cast<size_t>(k)].actuation;
  Eigen::Matrix<double, kFieldContactInputs, kLocal> d = Eigen::Matrix<double, kFieldContactInputs, kLocal>::Zero();
  d.block<2, 2>(0, kP1) = -kMPerMm * Mat2::Identity();
  d.block<2, 2>(0, kB1) = kMPerMm * Mat2::Identity();
  d.block<2, kNu>(2, kU) = a.jet.b;
  d.block<2, 2>(2, kP) = kMPerMm * a.jb;
  return d;
}

Mat2 TransportProblem::ballWeight(int k) const {
  Mat2 w = nodeWeight(k) * reference(k).ball_weight;
  if (k == intervals()) w += terminal_ball_weight_;
  return w;
}

void TransportProblem::stepInterval(double* z, int k) {
  Stage& s = stage_[0];
  const DragStepCoefficients& cf = grid_.drag(k);
  const Vec2 p = positionMm(z, k), v = velocityMmS(z, k), b = ballMm(z, k);
  actuation_.evaluate(p * kMPerMm, Eigen::Map<const Currents>(z + controlIndex(k)), 0, s.actuation);
  const Vec2 field = s.actuation.b;
  const Vec2 pushed = p + cf.pv * v + cf.pf * kMmPerM * (s.actuation.force + disturbance_n_);
  const double pf = cf.pf * kMmPerM;
  const double mobility = ball_mobility_[static_cast<size_t>(k)] * kMmPerM;
  // Unknowns y = (p_{k+1}, b_{k+1}) [mm]: R(y) = 0 is the implicit step, from the step without
  // the contact.
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  const auto residualAt = [&](const Vec4& y, int order, Vec4& r) {
    contact_.evaluate((y.tail<2>() - y.head<2>()) * kMPerMm, field, order, s.contact);
    r.head<2>() = y.head<2>() - (pushed - pf * s.contact.force);
    r.tail<2>() = y.tail<2>() - (b + mobility * s.contact.force);
  };
  Vec4 y;
  y << pushed, b;
  Vec4 r;
  residualAt(y, 1, r);
  for (int iteration = 0; iteration < kRolloutIterations && r.lpNorm<Eigen::Infinity>() > kRolloutTolerance;
       ++iteration) {
    // d Fc / d (b_{k+1} - p_{k+1}) per mm.
    const Mat2 jq = s.contact.jacobian.leftCols<2>() * kMPerMm;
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
  const Vec2 force = s.actuation.force + disturbance_n_ - s.contact.force;
  const int i = stateIndex(k + 1);
  Eigen::Map<Vec2>(z + i) = y.head<2>();
  Eigen::Map<Vec2>(z + i + 2) = cf.vv * v + cf.vf * kMmPerM * force;
  Eigen::Map<Vec2>(z + i + 4) = y.tail<2>();
}

void TransportProblem::rolloutStates(double* z) {
  for (int k = 0; k < intervals(); ++k) stepInterval(z, k);
  cached_order_ = -1;  // the stage cache now holds other points
}

double TransportProblem::objective(const double* z) {
  evaluate(z, 0);
  const TransportNmpcWeights& w = weights_;
  double cost = 0.0;
  for (int k = 1; k <= intervals(); ++k) {
    const TransportNodeReference& ref = reference(k);
    const Vec2 ball_error = ballMm(z, k) - ref.ball_mm;
    cost += ball_error.dot(ballWeight(k) * ball_error);
    cost += nodeWeight(k) * (ref.droplet_weight * (positionMm(z, k) - ref.droplet_mm).squaredNorm() +
                             ref.velocity_weight * (velocityMmS(z, k) - ref.droplet_velocity_mm_s).squaredNorm());
  }
  Currents previous = previous_currents_;
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlIndex(k));
    double stage = w.power_per_w * resistance_ohm_ * u.squaredNorm() + fieldCost(k, nullptr, nullptr);
    if (gap_weight_ > 0.0) stage += gapCost(k, nullptr, nullptr);
    cost += intervalWeight(k) * stage + w.current_rate_per_a2 * (u - previous).squaredNorm();
    previous = u;
  }
  return cost;
}

void TransportProblem::objectiveGradient(const double* z, double* gradient) {
  evaluate(z, 1);
  const TransportNmpcWeights& w = weights_;
  std::fill(gradient, gradient + variableCount(), 0.0);
  for (int k = 1; k <= intervals(); ++k) {
    const TransportNodeReference& ref = reference(k);
    const int i = stateIndex(k);
    Eigen::Map<Vec2>(gradient + i) += 2.0 * nodeWeight(k) * ref.droplet_weight * (positionMm(z, k) - ref.droplet_mm);
    Eigen::Map<Vec2>(gradient + i + 2) +=
        2.0 * nodeWeight(k) * ref.velocity_weight * (velocityMmS(z, k) - ref.droplet_velocity_mm_s);
    Eigen::Map<Vec2>(gradient + i + 4) += 2.0 * ballWeight(k) * (ballMm(z, k) - ref.ball_mm);
  }
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlIndex(k));
    const Currents previous =
        k == 0 ? previous_currents_ : Currents(Eigen::Map<const Currents>(z + controlIndex(k - 1)));
    Eigen::Map<Currents> gu(gradient + controlIndex(k));
    gu += intervalWeight(k) * 2.0 * w.power_per_w * resistance_ohm_ * u + 2.0 * w.current_rate_per_a2 * (u - previous);
    if (k > 0) Eigen::Map<Currents>(gradient + controlIndex(k - 1)) -= 2.0 * w.current_rate_per_a2 * (u - previous);
    Vec2 g_beta;
    fieldCost(k, &g_beta, nullptr);
    const ActuationData& a = stage_[static_cast<size_t>(k)].actuation;
    gu += intervalWeight(k) * kMtPerT * a.jet.b.transpose() * g_beta;
    // beta [mT] over p [mm]: the unit factors cancel.
    if (k > 0) Eigen::Map<Vec2>(gradient + stateIndex(k)) += intervalWeight(k) * a.jb.transpose() * g_beta;
    if (gap_weight_ > 0.0) {
      double d1 = 0.0;
      gapCost(k, &d1, nullptr);
      const LocalVector local = intervalWeight(k) * d1 * kMmPerM *
                                (stage_[static_cast<size_t>(k)].contact.gap_gradient * contactInputJacobian(k)).transpose();
      for (int i = firstLocal(k); i < kLocal; ++i) gradient[stateIndex(k) + i] += local(i);
    }
  }
}

void TransportProblem::constraints(const double* z, double* c) {
  evaluate(z, 0);
  for (int k = 0; k < intervals(); ++k) Eigen::Map<Eigen::Matrix<double, kNx, 1>>(c + kNx * k) = residual(z, k);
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

void TransportProblem::jacobianValues(const double* z, double* values) {
  evaluate(z, 1);
  for (int k = 0; k < intervals(); ++k) {
    const LocalJacobian j = localJacobian(k);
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

void TransportProblem::hessianValues(const double* z, double objective_factor, const double* lambda,
                                     double* values) {
  evaluate(z, 2);
  const TransportNmpcWeights& w = weights_;
  const double sigma = objective_factor;
  // The (x_{k+1}, x_{k+1}) part of interval k belongs to the next own block (or the terminal one).
  Eigen::Matrix<double, kNx, kNx> carry = Eigen::Matrix<double, kNx, kNx>::Zero();
  for (int k = 0; k < intervals(); ++k) {
    const Stage& s = stage_[static_cast<size_t>(k)];
    const ActuationData& a = s.actuation;
    const FieldContactJet& c = s.contact;
    const DragStepCoefficients& cf = grid_.drag(k);
    LocalMatrix h = LocalMatrix::Zero();

    // Node k's cost (k >= 1) and the carry from interval k - 1.
    if (k > 0) {
      const TransportNodeReference& ref = reference(k);
      h.block<kNx, kNx>(0, 0) += carry;
      h.block<2, 2>(kP, kP).diagonal().array() += sigma * 2.0 * nodeWeight(k) * ref.droplet_weight;
      h.block<2, 2>(kV, kV).diagonal().array() += sigma * 2.0 * nodeWeight(k) * ref.velocity_weight;
      h.block<2, 2>(kB, kB) += sigma * 2.0 * ballWeight(k);
    }

    // Stage costs: power, rate, field magnitude.
    const double rate_terms = k + 1 < intervals() ? 2.0 : 1.0;
    h.block<kNu, kNu>(kU, kU).diagonal().array() +=
        sigma * (intervalWeight(k) * 2.0 * w.power_per_w * resistance_ohm_ + rate_terms * 2.0 * w.current_rate_per_a2);
    {
      Vec2 g_beta;
      Mat2 h_beta;
      fieldCost(k, &g_beta, &h_beta);
      const double scale = sigma * intervalWeight(k);
      const Mat2x5 beta_du = kMtPerT * a.jet.b;
      Mat2x5 cross = a.jb.transpose() * h_beta * beta_du;  // (p_c, u_i)
      Mat2 pp = a.jb.transpose() * h_beta * a.jb;
      for (int r = 0; r < 2; ++r) {
        for (int col = 0; col < 2; ++col) cross.row(col) += g_beta(r) * a.jet.d1[static_cast<size_t>(col)].row(r);
        pp += g_beta(r) * kMPerMm * a.d2b_dp2[static_cast<size_t>(r)];
      }
      h.block<kNu, kNu>(kU, kU) += scale * beta_du.transpose() * h_beta * beta_du;
      h.block<kNu, 2>(kU, kP) += scale * cross.transpose();
      h.block<2, kNu>(kP, kU) += scale * cross;
      h.block<2, 2>(kP, kP) += scale * pp;
    }

    // Dynamics: Σ λ ∇²c = Σ_r (-m_r ∇²F_mag,r + (m_r - e_r) ∇²Fc_r) with m_r the droplet's
    // multipliers through pf and vf and e_r the ball's through h / c_ball.
    const double* l = lambda + kNx * k;
    const double mobility = ball_mobility_[static_cast<size_t>(k)] * kMmPerM;
    Vec2 contact_factor;
    for (int r = 0; r < 2; ++r) {
      const double m = kMmPerM * (l[r] * cf.pf + l[2 + r] * cf.vf);
      contact_factor(r) = m - mobility * l[4 + r];
      const auto rr = static_cast<size_t>(r);
      h.block<kNu, kNu>(kU, kU) -= m * a.d2f_di2[rr];
      const Mat2x5 up = kMPerMm * a.d2f_dp_di[rr];  // (p_c, u_i)
      h.block<kNu, 2>(kU, kP) -= m * up.transpose();
      h.block<2, kNu>(kP, kU) -= m * up;
      h.block<2, 2>(kP, kP) -= m * kMPerMm * kMPerMm * a.d2f_dp2[rr];
    }
    // Fc(w), w = (q, B): its local Jacobian D and the curvature of B(p_k, u_k).
    const Eigen::Matrix<double, kFieldContactInputs, kLocal> d = contactInputJacobian(k);
    FieldContactHessian weighted = contact_factor(0) * c.hessian[0] + contact_factor(1) * c.hessian[1];
    // Σ_r factor_r dFc_r/dB_s ∇²B_s, and the contact-gap cost's share of the same curvature.
    Vec2 field_weight = c.jacobian.rightCols<2>().transpose() * contact_factor;
    if (gap_weight_ > 0.0) {
      double d1 = 0.0, d2 = 0.0;
      gapCost(k, &d1, &d2);
      const double scale = sigma * intervalWeight(k);
      const LocalVector grad_gap = kMmPerM * (c.gap_gradient * d).transpose();
      h += scale * d2 * grad_gap * grad_gap.transpose();
      weighted += scale * d1 * kMmPerM * c.gap_hessian;
      field_weight += scale * d1 * kMmPerM * c.gap_gradient.tail<2>().transpose();
    }
    h += d.transpose() * weighted * d;
    for (int sidx = 0; sidx < 2; ++sidx) {
      Mat2x5 up;  // (p_c, u_i) of d²B_s
      for (int col = 0; col < 2; ++col) up.row(col) = kMPerMm * a.jet.d1[static_cast<size_t>(col)].row(sidx);
      h.block<kNu, 2>(kU, kP) += field_weight(sidx) * up.transpose();
      h.block<2, kNu>(kP, kU) += field_weight(sidx) * up;
      h.block<2, 2>(kP, kP) += field_weight(sidx) * kMPerMm * kMPerMm * a.d2b_dp2[static_cast<size_t>(sidx)];
    }

    const int first = firstLocal(k);
    for (int i = first; i < kP1; ++i) {
      for (int j = first; j <= i; ++j) *values++ = h(i, j);
    }
    for (int i = kP1; i < kLocal; ++i) {
      for (int j = first; j < kP1; ++j) *values++ = h(i, j);
    }
    if (k > 0) {
      for (int i = 0; i < kNu; ++i) *values++ = -sigma * 2.0 * w.current_rate_per_a2;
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
