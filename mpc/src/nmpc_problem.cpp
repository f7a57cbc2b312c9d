#include "ferro/mpc/nmpc_problem.hpp"

namespace ferro::mpc {
namespace {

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
    : ShootingProblem(rig, map, settings.steps_s, kNx, settings.weights.power_per_w,
                      settings.weights.current_rate_per_a2, "NmpcProblem"),
      weights_(settings.weights),
      references_(static_cast<size_t>(intervals() + 1)) {}

int NmpcProblem::jacobianNonZeros() const { return (kNx + kNx * kNu) * intervals() + kNx * kNx * (intervals() - 1); }

int NmpcProblem::hessianNonZeros() const {
  const int u_block = kNu * (kNu + 1) / 2;
  const int stage_block = kStage * (kStage + 1) / 2;
  return u_block + (stage_block + kNu) * (intervals() - 1) + kNx;
}

double NmpcProblem::deformationCost(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const {
  const NodeReference& ref = reference(k);
  const Vec2 b = a.b * kMtPerT;
  const Vec2 across(ref.axis.y(), -ref.axis.x());
  const double bd2 = ref.field_mt * ref.field_mt;
  const double sine = b.dot(across);  // |b| sin(angle error)
  const double excess = b.squaredNorm() - bd2;
  const double qa = weights_.axis / bd2;
  const double qm = weights_.field_magnitude_per_mt2 / (4.0 * bd2);
  if (grad_b != nullptr) *grad_b = 2.0 * qa * sine * across + 4.0 * qm * excess * b;
  if (hess_b != nullptr) {
    *hess_b = 2.0 * qa * across * across.transpose() + 4.0 * qm * (2.0 * b * b.transpose() + excess * Mat2::Identity());
  }
  return qa * sine * sine + qm * excess * excess;
}

void NmpcProblem::rollout(ShootingData& data, double* z) const {
  ActuationData& d = data.actuation[0];
  for (int k = 0; k < intervals(); ++k) {
    const Vec2 p = positionMm(z, k), v = velocityMmS(z, k);
    actuation().evaluate(p * kMPerMm, Eigen::Map<const Currents>(z + controlIndex(k)), 0, d);
    const int s = stateIndex(k + 1);
    Vec2 p_next, v_next;
    dragStep(k, p, v, d.force + disturbance(), p_next, v_next);
    Eigen::Map<Vec2>(z + s) = p_next;
    Eigen::Map<Vec2>(z + s + 2) = v_next;
  }
}

double NmpcProblem::nodeCost(const ShootingData&, const double* z) const {
  const NmpcWeights& w = weights_;
  double cost = 0.0;
  for (int k = 1; k <= intervals(); ++k) {
    const NodeReference& ref = reference(k);
    cost += nodeWeight(k) * (w.position_per_mm2 * (positionMm(z, k) - ref.position_mm).squaredNorm() +
                             w.velocity_per_mm2_s2 * (velocityMmS(z, k) - ref.velocity_mm_s).squaredNorm());
  }
  cost += w.terminal_position_per_mm2 * (positionMm(z, intervals()) - reference(intervals()).position_mm).squaredNorm();
  return cost;
}

void NmpcProblem::addStageCost(const ShootingData& data, int k, double& stage) const {
  if (!reference(k).has_deformation) return;
  stage += deformationCost(data.actuation[static_cast<size_t>(k)], k, nullptr, nullptr);
}

void NmpcProblem::addNodeGradient(const ShootingData&, const double* z, double* gradient) const {
  const NmpcWeights& w = weights_;
  for (int k = 1; k <= intervals(); ++k) {
    const NodeReference& ref = reference(k);
    Eigen::Map<Vec2> gp(gradient + stateIndex(k));
    Eigen::Map<Vec2> gv(gradient + stateIndex(k) + 2);
    gp += 2.0 * nodeWeight(k) * w.position_per_mm2 * (positionMm(z, k) - ref.position_mm);
    gv += 2.0 * nodeWeight(k) * w.velocity_per_mm2_s2 * (velocityMmS(z, k) - ref.velocity_mm_s);
  }
  Eigen::Map<Vec2>(gradient + stateIndex(intervals())) +=
      2.0 * w.terminal_position_per_mm2 * (positionMm(z, intervals()) - reference(intervals()).position_mm);
}

void NmpcProblem::addStageGradient(const ShootingData& data, int k, double* gradient) const {
  if (!reference(k).has_deformation) return;
  const ActuationData& a = data.actuation[static_cast<size_t>(k)];
  Vec2 gb;
  deformationCost(a, k, &gb, nullptr);
  addFieldCostGradient(a, k, gb, gradient);
}

void NmpcProblem::evaluateConstraints(const ShootingData& data, const double* z, double* c) const {
  for (int k = 0; k < intervals(); ++k) {
    Vec2 p_next, v_next;
    dragStep(k, positionMm(z, k), velocityMmS(z, k), data.actuation[static_cast<size_t>(k)].force + disturbance(),
             p_next, v_next);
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

void NmpcProblem::evaluateJacobian(const ShootingData& data, double* values) const {
  for (int k = 0; k < intervals(); ++k) {
    const DragStepCoefficients& cf = grid().drag(k);
    const ActuationData& d = data.actuation[static_cast<size_t>(k)];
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

void NmpcProblem::evaluateHessian(const ShootingData& data, double sigma, const double* lambda, double* values) const {
  const NmpcWeights& w = weights_;
  for (int k = 0; k < intervals(); ++k) {
    const ActuationData& d = data.actuation[static_cast<size_t>(k)];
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
    uu.diagonal().array() += controlCurvature(k, sigma);
    if (reference(k).has_deformation) {
      Vec2 gb;
      Mat2 hb;
      deformationCost(d, k, &gb, &hb);
      addFieldCostCurvature(d, gb, hb, sigma * intervalWeight(k), uu, up, pp);
    }
    addForceCurvature(d, forceMultipliers(k, lambda), uu, up, pp);
    if (k == 0) {
      values = writeLowerTriangle<kNu>(uu, values);
      continue;
    }
    values = writeLowerTriangle<kStage>(h, values);
    for (int i = 0; i < kNu; ++i) *values++ = rateCoupling(sigma);
  }
  for (int j = 0; j < kNx; ++j) {
    const double q = j < 2 ? nodeWeight(intervals()) * w.position_per_mm2 + w.terminal_position_per_mm2
                           : nodeWeight(intervals()) * w.velocity_per_mm2_s2;
    *values++ = sigma * 2.0 * q;
  }
}

}  // namespace ferro::mpc
