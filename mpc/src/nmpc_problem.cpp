#include "ferro/mpc/nmpc_problem.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>

namespace ferro::mpc {
namespace {

/// An interval's curvature block over (x_k = p, v; u_k), adjacent in z.
constexpr int kLocal = NmpcProblem::kNx + NmpcProblem::kNu;
using LocalMatrix = Eigen::Matrix<double, kLocal, kLocal>;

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

/// Entries of a tolerance row beside u_k and p_k: its slacks.
constexpr int kAxisRowSlacks = 2;
constexpr int kFieldRowSlacks = 3;
/// A node without a tolerance holds its row's function here, inside the slack's bound.
constexpr double kAxisWithoutTolerance = -1.0;
constexpr double kFieldWithoutBand = 0.5;

/// A row function that does not depend on β (a node without that tolerance): `value`, no
/// derivatives.
double constantRow(double value, Vec2* grad_b, Mat2* hess_b) {
  if (grad_b != nullptr) grad_b->setZero();
  if (hess_b != nullptr) hess_b->setZero();
  return value;
}

}  // namespace

NmpcProblem::NmpcProblem(const Rig& rig, const FieldMap& map, const NmpcSettings& settings)
    : ShootingProblem(rig, map, settings.steps_s, kNx, settings.weights.power_per_w,
                      settings.weights.current_rate_per_a2, "NmpcProblem", kNs, kRows - kNx),
      weights_(settings.weights),
      references_(static_cast<size_t>(intervals() + 1)) {
  if (!(weights_.axis_beyond_tolerance > 0.0) || !(weights_.field_beyond_band > 0.0)) {
    throw std::invalid_argument("NmpcProblem: the tolerances' penalties must be > 0 (they scale their slacks)");
  }
}

int NmpcProblem::jacobianNonZeros() const {
  const int dynamics = (kNx + kNx * kNu) * intervals() + kNx * kNx * (intervals() - 1);
  const int tolerance_rows = (2 * kNu + kAxisRowSlacks + kFieldRowSlacks) * intervals() + 2 * 2 * (intervals() - 1);
  return dynamics + tolerance_rows;
}

int NmpcProblem::hessianNonZeros() const {
  const int u_block = kNu * (kNu + 1) / 2;
  const int local_block = kLocal * (kLocal + 1) / 2;
  return u_block + (local_block + kNu) * (intervals() - 1) + kNx;
}

double NmpcProblem::deformationCost(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const {
  const NodeReference& ref = reference(k);
  const Vec2 b = a.b * kMtPerT;
  const Vec2 across(ref.field_axis.y(), -ref.field_axis.x());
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

double NmpcProblem::axisExcess(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const {
  const NodeReference& ref = reference(k);
  if (!ref.has_deformation || ref.axis_tolerance_rad <= 0.0) return constantRow(kAxisWithoutTolerance, grad_b, hess_b);
  const Vec2 b = a.b * kMtPerT;
  const Vec2 across(ref.field_axis.y(), -ref.field_axis.x());
  const double allowed = std::pow(std::sin(ref.axis_tolerance_rad), 2);
  const double scale = 1.0 / (ref.field_mt * ref.field_mt);
  const double sine = b.dot(across);
  if (grad_b != nullptr) *grad_b = 2.0 * scale * (sine * across - allowed * b);
  if (hess_b != nullptr) *hess_b = 2.0 * scale * (across * across.transpose() - allowed * Mat2::Identity());
  return scale * (sine * sine - allowed * b.squaredNorm());
}

double NmpcProblem::fieldBand(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const {
  const NodeReference& ref = reference(k);
  if (!ref.has_deformation || ref.field_high_mt <= 0.0) return constantRow(kFieldWithoutBand, grad_b, hess_b);
  const Vec2 b = a.b * kMtPerT;
  const double low2 = ref.field_low_mt * ref.field_low_mt;
  const double width = ref.field_high_mt * ref.field_high_mt - low2;
  if (grad_b != nullptr) *grad_b = 2.0 / width * b;
  if (hess_b != nullptr) *hess_b = 2.0 / width * Mat2::Identity();
  return (b.squaredNorm() - low2) / width;
}

void NmpcProblem::slackBounds(double* lower, double* upper) const {
  lower[kAxisWithin] = -kNoBound;
  upper[kAxisWithin] = 0.0;
  lower[kFieldWithin] = 0.0;
  upper[kFieldWithin] = 1.0;
  for (int excess : {kAxisBeyond, kFieldAbove, kFieldBelow}) {
    lower[excess] = 0.0;
    upper[excess] = kNoBound;
  }
}

void NmpcProblem::fitSlacks(const ActuationData& a, int k, double* slacks) const {
  const double axis = axisExcess(a, k, nullptr, nullptr);
  slacks[kAxisWithin] = std::min(axis, 0.0);
  slacks[kAxisBeyond] = weights_.axis_beyond_tolerance * std::max(axis, 0.0);
  const double field = fieldBand(a, k, nullptr, nullptr);
  slacks[kFieldWithin] = std::clamp(field, 0.0, 1.0);
  slacks[kFieldAbove] = weights_.field_beyond_band * std::max(field - 1.0, 0.0);
  slacks[kFieldBelow] = weights_.field_beyond_band * std::max(-field, 0.0);
}

void NmpcProblem::rollout(ShootingData& data, double* z) const {
  ActuationData& d = data.actuation[0];
  for (int k = 0; k < intervals(); ++k) {
    const Vec2 p = positionMm(z, k), v = velocityMmS(z, k);
    actuation().evaluate(p * kMPerMm, Eigen::Map<const Currents>(z + controlIndex(k)), 0, d);
    fitSlacks(d, k, z + slackIndex(k));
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
  // The tolerances' penalties (the excess slacks carry ρ), weighed by their interval's length.
  for (int k = 0; k < intervals(); ++k) {
    const double* slack = z + slackIndex(k);
    cost += intervalWeight(k) * (slack[kAxisBeyond] + slack[kFieldAbove] + slack[kFieldBelow]);
  }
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
  for (int k = 0; k < intervals(); ++k) {
    double* slack = gradient + slackIndex(k);
    for (int excess : {kAxisBeyond, kFieldAbove, kFieldBelow}) slack[excess] += intervalWeight(k);
  }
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
    const ActuationData& a = data.actuation[static_cast<size_t>(k)];
    Vec2 p_next, v_next;
    dragStep(k, positionMm(z, k), velocityMmS(z, k), a.force + disturbance(), p_next, v_next);
    double* row = c + rowIndex(k);
    Eigen::Map<Vec2> position_row(row), velocity_row(row + 2);
    position_row = positionMm(z, k + 1) - p_next;
    velocity_row = velocityMmS(z, k + 1) - v_next;
    const double* slack = z + slackIndex(k);
    row[kAxisRow] =
        axisExcess(a, k, nullptr, nullptr) - slack[kAxisWithin] - slack[kAxisBeyond] / weights_.axis_beyond_tolerance;
    row[kFieldRow] = fieldBand(a, k, nullptr, nullptr) - slack[kFieldWithin] -
                     (slack[kFieldAbove] - slack[kFieldBelow]) / weights_.field_beyond_band;
  }
}

void NmpcProblem::jacobianStructure(int* rows, int* cols) const {
  for (int k = 0; k < intervals(); ++k) {
    const int row0 = rowIndex(k);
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
    if (k > 0) {
      for (int j = 0; j < kNx; ++j) {
        for (int i = 0; i < kNx; ++i) {
          *rows++ = row0 + j;
          *cols++ = stateIndex(k) + i;
        }
      }
    }
    // Each tolerance row: u_k, p_k (k >= 1), its slacks.
    const auto row_of = [&](int row, std::initializer_list<int> slacks) {
      for (int i = 0; i < kNu; ++i) {
        *rows++ = row0 + row;
        *cols++ = controlIndex(k) + i;
      }
      for (int i = 0; k > 0 && i < 2; ++i) {
        *rows++ = row0 + row;
        *cols++ = stateIndex(k) + i;
      }
      for (int slack : slacks) {
        *rows++ = row0 + row;
        *cols++ = slackIndex(k) + slack;
      }
    };
    row_of(kAxisRow, {kAxisWithin, kAxisBeyond});
    row_of(kFieldRow, {kFieldWithin, kFieldAbove, kFieldBelow});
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
    if (k > 0) {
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
    // The tolerance rows through β: dβ/du [mT/A], dβ/dp [mT/mm = T/m]; then their slacks.
    const auto row_of = [&](const Vec2& g, std::initializer_list<double> slacks) {
      const Eigen::Matrix<double, 1, kNu> du = kMtPerT * g.transpose() * d.jet.b;
      for (int i = 0; i < kNu; ++i) *values++ = du(i);
      if (k > 0) {
        const Eigen::RowVector2d dp = g.transpose() * d.jb;
        *values++ = dp(0);
        *values++ = dp(1);
      }
      for (double slack : slacks) *values++ = slack;
    };
    Vec2 g;
    axisExcess(d, k, &g, nullptr);
    row_of(g, {-1.0, -1.0 / weights_.axis_beyond_tolerance});
    fieldBand(d, k, &g, nullptr);
    row_of(g, {-1.0, -1.0 / weights_.field_beyond_band, 1.0 / weights_.field_beyond_band});
  }
}

void NmpcProblem::hessianStructure(int* rows, int* cols) const {
  lowerTriangleStructure(controlIndex(0), kNu, rows, cols);
  for (int k = 1; k < intervals(); ++k) {
    lowerTriangleStructure(stateIndex(k), kLocal, rows, cols);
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
    LocalMatrix h = LocalMatrix::Zero();
    auto pp = h.block<2, 2>(0, 0);
    auto vv = h.block<2, 2>(2, 2);
    auto uu = h.block<kNu, kNu>(kNx, kNx);
    auto up = h.block<kNu, 2>(kNx, 0);
    if (k > 0) {
      pp.diagonal().array() += sigma * 2.0 * nodeWeight(k) * w.position_per_mm2;
      vv.diagonal().array() += sigma * 2.0 * nodeWeight(k) * w.velocity_per_mm2_s2;
    }
    uu.diagonal().array() += controlCurvature(k, sigma);
    Vec2 g;
    Mat2 hb;
    if (reference(k).has_deformation) {
      deformationCost(d, k, &g, &hb);
      addFieldCostCurvature(d, g, hb, sigma * intervalWeight(k), uu, up, pp);
    }
    addForceCurvature(d, forceMultipliers(k, lambda), uu, up, pp);
    // The tolerance rows' curvature, Σ μ ∇²(row) through β (the slacks enter linearly).
    const double* mu = lambda + rowIndex(k);
    axisExcess(d, k, &g, &hb);
    addFieldCostCurvature(d, g, hb, mu[kAxisRow], uu, up, pp);
    fieldBand(d, k, &g, &hb);
    addFieldCostCurvature(d, g, hb, mu[kFieldRow], uu, up, pp);
    if (k == 0) {
      values = writeLowerTriangle<kNu>(uu, values);
      continue;
    }
    values = writeLowerTriangle<kLocal>(h, values);
    for (int i = 0; i < kNu; ++i) *values++ = rateCoupling(sigma);
  }
  for (int j = 0; j < kNx; ++j) {
    const double q = j < 2 ? nodeWeight(intervals()) * w.position_per_mm2 + w.terminal_position_per_mm2
                           : nodeWeight(intervals()) * w.velocity_per_mm2_s2;
    *values++ = sigma * 2.0 * q;
  }
}

}  // namespace ferro::mpc
