#include "ferro/mpc/nmpc_problem.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace ferro::mpc {
namespace {

constexpr double kMmPerM = 1e3;
constexpr double kMPerMm = 1e-3;
constexpr double kMtPerT = 1e3;

using StageMatrix = Eigen::Matrix<double, NmpcProblem::kStage, NmpcProblem::kStage>;

/// Writes the lower triangle of a dense symmetric block, row by row, in the order of
/// the structure emitted by lowerTriangleStructure.
template <int Size>
double* writeLowerTriangle(const Eigen::Matrix<double, Size, Size>& block, double* out) {
  for (int i = 0; i < Size; ++i) {
    for (int j = 0; j <= i; ++j) *out++ = block(i, j);
  }
  return out;
}

void lowerTriangleStructure(int offset, int size, int*& rows, int*& cols) {
  for (int i = 0; i < size; ++i) {
    for (int j = 0; j <= i; ++j) {
      *rows++ = offset + i;
      *cols++ = offset + j;
    }
  }
}

}  // namespace

NmpcProblem::NmpcProblem(const Rig& rig, const FieldMap& map, const NmpcSettings& settings)
    : actuation_(map, rig.droplet.forceCoefficient()),
      weights_(settings.weights),
      grid_(rig, settings.steps_s, "NmpcProblem"),
      limit_(rig.coils.max_current_a),
      resistance_ohm_(rig.coils.resistance_ohm) {
  references_.resize(static_cast<size_t>(intervals() + 1));
  stage_.resize(static_cast<size_t>(intervals()));
  cached_z_.assign(static_cast<size_t>(variableCount()), 0.0);
}

int NmpcProblem::jacobianNonZeros() const { return (kNx + kNx * kNu) * intervals() + kNx * kNx * (intervals() - 1); }

int NmpcProblem::hessianNonZeros() const {
  const int u_block = kNu * (kNu + 1) / 2;
  const int stage_block = kStage * (kStage + 1) / 2;
  return u_block + (stage_block + kNu) * (intervals() - 1) + kNx;
}

void NmpcProblem::setInitialState(const Vec2& position_m, const Vec2& velocity_m_s) {
  initial_position_mm_ = position_m * kMmPerM;
  initial_velocity_mm_s_ = velocity_m_s * kMmPerM;
}

Vec2 NmpcProblem::positionMm(const double* z, int k) const {
  if (k == 0) return initial_position_mm_;
  const int i = stateIndex(k);
  return Vec2(z[i], z[i + 1]);
}

Vec2 NmpcProblem::velocityMmS(const double* z, int k) const {
  if (k == 0) return initial_velocity_mm_s_;
  const int i = stateIndex(k) + 2;
  return Vec2(z[i], z[i + 1]);
}

void NmpcProblem::evaluate(const double* z, int order) {
  const size_t bytes = sizeof(double) * static_cast<size_t>(variableCount());
  if (cached_order_ >= order && std::memcmp(z, cached_z_.data(), bytes) == 0) return;
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlIndex(k));
    actuation_.evaluate(positionMm(z, k) * kMPerMm, u, order, stage_[static_cast<size_t>(k)]);
  }
  std::memcpy(cached_z_.data(), z, bytes);
  cached_order_ = order;
}

double NmpcProblem::deformationCost(int k, Vec2* grad_b, Mat2* hess_b) const {
  const NodeReference& ref = reference(k);
  const ActuationData& d = stage_[static_cast<size_t>(k)];
  const Vec2 b = d.b * kMtPerT;
  const Vec2 across(ref.axis.y(), -ref.axis.x());
  const double bd2 = ref.field_mt * ref.field_mt;
  const double sine = b.dot(across);       // |b| sin(angle error)
  const double excess = b.squaredNorm() - bd2;
  const double qa = weights_.axis / bd2;
  const double qm = weights_.field_magnitude_per_mt2 / (4.0 * bd2);
  if (grad_b != nullptr) *grad_b = 2.0 * qa * sine * across + 4.0 * qm * excess * b;
  if (hess_b != nullptr) {
    *hess_b = 2.0 * qa * across * across.transpose() + 4.0 * qm * (2.0 * b * b.transpose() + excess * Mat2::Identity());
  }
  return qa * sine * sine + qm * excess * excess;
}

void NmpcProblem::rolloutStates(double* z) {
  ActuationData& d = stage_[0];
  for (int k = 0; k < intervals(); ++k) {
    const DragStepCoefficients& cf = grid_.drag(k);
    const Vec2 p = positionMm(z, k), v = velocityMmS(z, k);
    actuation_.evaluate(p * kMPerMm, Eigen::Map<const Currents>(z + controlIndex(k)), 0, d);
    const Vec2 force = d.force + disturbance_n_;
    const int s = stateIndex(k + 1);
    Eigen::Map<Vec2>(z + s) = p + cf.pv * v + cf.pf * kMmPerM * force;
    Eigen::Map<Vec2>(z + s + 2) = cf.vv * v + cf.vf * kMmPerM * force;
  }
  cached_order_ = -1;  // the stage cache now holds other points
}

double NmpcProblem::objective(const double* z) {
  evaluate(z, 0);
  const NmpcWeights& w = weights_;
  double cost = 0.0;
  for (int k = 1; k <= intervals(); ++k) {
    const NodeReference& ref = reference(k);
    cost += nodeWeight(k) * (w.position_per_mm2 * (positionMm(z, k) - ref.position_mm).squaredNorm() +
                             w.velocity_per_mm2_s2 * (velocityMmS(z, k) - ref.velocity_mm_s).squaredNorm());
  }
  cost += w.terminal_position_per_mm2 * (positionMm(z, intervals()) - reference(intervals()).position_mm).squaredNorm();
  Currents previous = previous_currents_;
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlIndex(k));
    double stage = w.power_per_w * resistance_ohm_ * u.squaredNorm();
    if (reference(k).has_deformation) stage += deformationCost(k, nullptr, nullptr);
    cost += intervalWeight(k) * stage + w.current_rate_per_a2 * (u - previous).squaredNorm();
    previous = u;
  }
  return cost;
}

void NmpcProblem::objectiveGradient(const double* z, double* gradient) {
  evaluate(z, 1);
  const NmpcWeights& w = weights_;
  std::fill(gradient, gradient + variableCount(), 0.0);
  for (int k = 1; k <= intervals(); ++k) {
    const NodeReference& ref = reference(k);
    Eigen::Map<Vec2> gp(gradient + stateIndex(k));
    Eigen::Map<Vec2> gv(gradient + stateIndex(k) + 2);
    gp += 2.0 * nodeWeight(k) * w.position_per_mm2 * (positionMm(z, k) - ref.position_mm);
    gv += 2.0 * nodeWeight(k) * w.velocity_per_mm2_s2 * (velocityMmS(z, k) - ref.velocity_mm_s);
  }
  Eigen::Map<Vec2>(gradient + stateIndex(intervals())) +=
      2.0 * w.terminal_position_per_mm2 * (positionMm(z, intervals()) - reference(intervals()).position_mm);
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlIndex(k));
    const Currents previous = k == 0 ? previous_currents_ : Currents(Eigen::Map<const Currents>(z + controlIndex(k - 1)));
    Eigen::Map<Currents> gu(gradient + controlIndex(k));
    gu += intervalWeight(k) * 2.0 * w.power_per_w * resistance_ohm_ * u + 2.0 * w.current_rate_per_a2 * (u - previous);
    if (k > 0) Eigen::Map<Currents>(gradient + controlIndex(k - 1)) -= 2.0 * w.current_rate_per_a2 * (u - previous);
    if (reference(k).has_deformation) {
      Vec2 gb;
      deformationCost(k, &gb, nullptr);
      const ActuationData& d = stage_[static_cast<size_t>(k)];
      gu += intervalWeight(k) * kMtPerT * d.jet.b.transpose() * gb;
      // b [mT] over p [mm]: the two unit factors cancel.
      if (k > 0) Eigen::Map<Vec2>(gradient + stateIndex(k)) += intervalWeight(k) * d.jb.transpose() * gb;
    }
  }
}

void NmpcProblem::constraints(const double* z, double* c) {
  evaluate(z, 0);
  for (int k = 0; k < intervals(); ++k) {
    const DragStepCoefficients& cf = grid_.drag(k);
    const Vec2 force = stage_[static_cast<size_t>(k)].force + disturbance_n_;
    const Vec2 p = positionMm(z, k), v = velocityMmS(z, k);
    const Vec2 p_next = p + cf.pv * v + cf.pf * kMmPerM * force;
    const Vec2 v_next = cf.vv * v + cf.vf * kMmPerM * force;
    Eigen::Map<Vec2>(c + kNx * k) = positionMm(z, k + 1) - p_next;
    Eigen::Map<Vec2>(c + kNx * k + 2) = velocityMmS(z, k + 1) - v_next;
  }
}

void NmpcProblem::jacobianStructure(int* rows, int* cols) const {
  for (int k = 0; k < intervals(); ++k) {
    const int row0 = kNx * k;
    for (int j = 0; j < kNx; ++j) {
      *rows++ = row0 + j;
      *cols++ = stateIndex(k + 1) + j;
    }
    for (int j = 0; j < kNx; ++j) {
      for (int i = 0; i < kNu; ++i) {
        *rows++ = row0 + j;
        *cols++ = controlIndex(k) + i;
      }
    }
    if (k == 0) continue;
    for (int j = 0; j < kNx; ++j) {
      for (int i = 0; i < kNx; ++i) {
        *rows++ = row0 + j;
        *cols++ = stateIndex(k) + i;
      }
    }
  }
}

void NmpcProblem::jacobianValues(const double* z, double* values) {
  evaluate(z, 1);
  for (int k = 0; k < intervals(); ++k) {
    const DragStepCoefficients& cf = grid_.drag(k);
    const ActuationData& d = stage_[static_cast<size_t>(k)];
    for (int j = 0; j < kNx; ++j) *values++ = 1.0;
    // Rows p_r then v_r; F in N, states in mm.
    for (int j = 0; j < kNx; ++j) {
      const double coefficient = (j < 2 ? cf.pf : cf.vf) * kMmPerM;
      for (int i = 0; i < kNu; ++i) *values++ = -coefficient * d.df_di(j % 2, i);
    }
    if (k == 0) continue;
    for (int j = 0; j < kNx; ++j) {
      const int r = j % 2;
      const double force_coefficient = (j < 2 ? cf.pf : cf.vf);  // mm/N · N/mm·... units cancel
      const double velocity_coefficient = (j < 2 ? cf.pv : cf.vv);
      for (int i = 0; i < kNx; ++i) {
        const int c = i % 2;
        double value = 0.0;
        if (i < 2) {
          value = force_coefficient * d.df_dp(r, c) + (j < 2 && r == c ? 1.0 : 0.0);
        } else {
          value = r == c ? velocity_coefficient : 0.0;
        }
        *values++ = -value;
      }
    }
  }
}

void NmpcProblem::hessianStructure(int* rows, int* cols) const {
  lowerTriangleStructure(controlIndex(0), kNu, rows, cols);
  for (int k = 1; k < intervals(); ++k) {
    lowerTriangleStructure(stateIndex(k), kStage, rows, cols);
    for (int i = 0; i < kNu; ++i) {
      *rows++ = controlIndex(k) + i;
      *cols++ = controlIndex(k - 1) + i;
    }
  }
  for (int j = 0; j < kNx; ++j) {
    *rows++ = stateIndex(intervals()) + j;
    *cols++ = stateIndex(intervals()) + j;
  }
}

void NmpcProblem::hessianValues(const double* z, double objective_factor, const double* lambda, double* values) {
  evaluate(z, 2);
  const NmpcWeights& w = weights_;
  const double sigma = objective_factor;
  for (int k = 0; k < intervals(); ++k) {
    const ActuationData& d = stage_[static_cast<size_t>(k)];
    const DragStepCoefficients& cf = grid_.drag(k);
    // Local block over (p [mm], v [mm/s], u [A]); for k = 0 only the u part is a variable.
    StageMatrix h = StageMatrix::Zero();
    auto pp = h.block<2, 2>(0, 0);
    auto vv = h.block<2, 2>(2, 2);
    auto uu = h.block<kNu, kNu>(kNx, kNx);
    auto up = h.block<kNu, 2>(kNx, 0);
    if (k > 0) {
      pp.diagonal().array() += sigma * 2.0 * nodeWeight(k) * w.position_per_mm2;
      vv.diagonal().array() += sigma * 2.0 * nodeWeight(k) * w.velocity_per_mm2_s2;
    }
    const double rate_terms = k + 1 < intervals() ? 2.0 : 1.0;
    uu.diagonal().array() +=
        sigma * (intervalWeight(k) * 2.0 * w.power_per_w * resistance_ohm_ + rate_terms * 2.0 * w.current_rate_per_a2);
    if (reference(k).has_deformation) {
      Vec2 gb;
      Mat2 hb;
      deformationCost(k, &gb, &hb);
      const Mat2x5 db_du = kMtPerT * d.jet.b;
      const double s = sigma * intervalWeight(k);
      uu += s * db_du.transpose() * hb * db_du;
      Mat2x5 cross = d.jb.transpose() * hb * db_du;  // (p_c, u_i)
      Mat2 ppd = d.jb.transpose() * hb * d.jb;
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) cross.row(c) += gb(r) * d.jet.d1[static_cast<size_t>(c)].row(r);
        ppd += gb(r) * kMPerMm * d.d2b_dp2[static_cast<size_t>(r)];
      }
      up += s * cross.transpose();
      pp += s * ppd;
    }
    // Dynamics: Σ_j λ_j ∇²c_j = −Σ_r (λ_{p_r} pf + λ_{v_r} vf) ∇²F_r, F in N and p in mm.
    for (int r = 0; r < 2; ++r) {
      const double mult = -kMmPerM * (lambda[kNx * k + r] * cf.pf + lambda[kNx * k + 2 + r] * cf.vf);
      uu += mult * d.d2f_di2[static_cast<size_t>(r)];
      up += mult * kMPerMm * d.d2f_dp_di[static_cast<size_t>(r)].transpose();
      pp += mult * kMPerMm * kMPerMm * d.d2f_dp2[static_cast<size_t>(r)];
    }
    if (k == 0) {
      values = writeLowerTriangle<kNu>(uu, values);
      continue;
    }
    h.block<2, kNu>(0, kNx) = up.transpose();
    values = writeLowerTriangle<kStage>(h, values);
    for (int i = 0; i < kNu; ++i) *values++ = -sigma * 2.0 * w.current_rate_per_a2;
  }
  for (int j = 0; j < kNx; ++j) {
    const double q = j < 2 ? nodeWeight(intervals()) * w.position_per_mm2 + w.terminal_position_per_mm2
                           : nodeWeight(intervals()) * w.velocity_per_mm2_s2;
    *values++ = sigma * 2.0 * q;
  }
}

}  // namespace ferro::mpc
