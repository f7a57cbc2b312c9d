#pragma once
// The optimal-control problem the NMPC solves each cycle, as plain functions of the decision
// vector: objective, constraints and their exact first and second derivatives. No solver here;
// the Ipopt adapter (shooting_tnlp) only forwards to it, so every derivative is testable alone.
// What is shared with the transport problem (units, parameters, power and rate costs, the field
// cost's chain rule, the force's curvature) is ShootingProblem's; this adds its own costs.
//
// Multiple shooting over N control intervals of lengths h_k. Decision vector z, per interval k:
//   u_k (5 coil currents [A]) at 14k, the tolerance slacks s_k at 14k + 5, then
//   x_{k+1} = (p [mm], v [mm/s]) at 14k + 10.
// Constraints per interval, x_0 given: c_k = x_{k+1} − f_k(x_k, u_k) = 0 (4 rows), with
//   f_k: p+ = p + pv v + pf (F(p, u) + d), v+ = vv v + vf (F(p, u) + d)
// the exact drag step of eq. (8) for the force held over h_k (DropletDynamics), F = k (B·∇)B;
// then the two tolerance rows on β = B(p_k, u_k) [mT] (soft bounds with an exact penalty):
//   axis:  a(β) = [(β·f⊥)² − sin²(tol) |β|²] / |β_ref|² = w_a + e_a/ρ_a,  w_a ≤ 0 ≤ e_a:
//          the field within tol of f, the wanted axis one axis time constant τ later, unless
//          e_a > 0; the droplet turns its axis towards ±B τ late (docs/plant.md), and a field
//          that leads the wanted axis by τ holds the axis on it (θ̇ = (θ_B − θ)/τ with
//          θ_B = θ_ref + τ θ̇_ref gives θ = θ_ref);
//   field: m(β) = (|β|² − β_lo²) / (β_hi² − β_lo²) = w_m + (e_+ − e_−)/ρ_m,  0 ≤ w_m ≤ 1,
//          e_± ≥ 0: |β| (hence σ) within its band unless e_± > 0.
// A node without a tolerance holds its row at a constant inside its bound (a = −1, m = ½).
// Cost: tracking of the time-parameterised reference at every node, deformation (the field
// along f and its magnitude, when the reference has one), e_a + e_+ + e_− per interval: ρ times
// how far each bound is exceeded, an ℓ1 penalty, exact, so the tolerance holds wherever the
// coils can meet it for ρ above the multiplier of the hard bound. (The excess slacks carry ρ
// so that the cost's gradient stays O(1): a gradient of ρ = 2e4 made Ipopt scale the whole
// objective down by as much and stop early.) Then power Σ R I² and current rate.

#include <vector>

#include "ferro/model/actuation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/shooting_problem.hpp"

namespace ferro::mpc {

/// What the reference asks for at one node of the grid.
struct NodeReference {
  Vec2 position_mm = Vec2::Zero();
  Vec2 velocity_mm_s = Vec2::Zero();
  bool has_deformation = false;
  /// The field's wanted direction (unit, axial): the long axis wanted one axis time constant
  /// later, so that the lagging axis follows the reference (see above).
  Vec2 field_axis = Vec2::UnitX();
  /// |B| that gives the wanted σ [mT].
  double field_mt = 0.0;
  /// How far the field may be from `field_axis` [rad]; 0: no tolerance, only the axis weight.
  double axis_tolerance_rad = 0.0;
  /// |B| in [field_low_mt, field_high_mt] keeps σ within its tolerance; field_high_mt 0: no band.
  double field_low_mt = 0.0;
  double field_high_mt = 0.0;
};

class NmpcProblem final : public ShootingProblem {
 public:
  static constexpr int kNu = kNumCoils;
  static constexpr int kNx = 4;
  /// The tolerance slacks of an interval, in this order.
  enum Slack { kAxisWithin, kAxisBeyond, kFieldWithin, kFieldAbove, kFieldBelow, kNs };
  /// The tolerance rows of an interval, after its dynamics rows.
  enum Row { kAxisRow = kNx, kFieldRow, kRows };
  static constexpr int kStage = kNu + kNs + kNx;

  /// The map must outlive the problem.
  NmpcProblem(const Rig& rig, const FieldMap& map, const NmpcSettings& settings);

  int jacobianNonZeros() const override;
  int hessianNonZeros() const override;
  void jacobianStructure(int* rows, int* cols) const override;
  void hessianStructure(int* rows, int* cols) const override;

  static int controlIndex(int k) { return kStage * k; }
  static int slackIndex(int k) { return kStage * k + kNu; }
  /// Index of x_k, k >= 1 (x_0 is a parameter).
  static int stateIndex(int k) { return kStage * (k - 1) + kNu + kNs; }
  static int rowIndex(int k) { return kRows * k; }

  // Parameters of one solve (and the disturbance and previous currents of ShootingProblem).
  /// Initial state in SI.
  void setInitialState(const Vec2& position_m, const Vec2& velocity_m_s) {
    setInitialDroplet(position_m, velocity_m_s);
  }
  /// Reference at node k = 0..N (node k is the start of interval k; node N the end).
  NodeReference& reference(int node) { return references_[static_cast<size_t>(node)]; }
  const NodeReference& reference(int node) const { return references_[static_cast<size_t>(node)]; }

 private:
  /// The deformation cost of interval k (the field along field_axis, its magnitude) and its
  /// derivatives in β = B [mT].
  double deformationCost(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const;
  /// The tolerance rows' functions of interval k, a(β) and m(β), and their derivatives in β
  /// (zero where the node has no tolerance).
  double axisExcess(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const;
  double fieldBand(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const;
  /// Slacks that satisfy interval k's tolerance rows at its β with the least penalty.
  void fitSlacks(const ActuationData& a, int k, double* slacks) const;

  void slackBounds(double* lower, double* upper) const override;
  double nodeCost(const ShootingData& data, const double* z) const override;
  void addStageCost(const ShootingData& data, int k, double& stage) const override;
  void addNodeGradient(const ShootingData& data, const double* z, double* gradient) const override;
  void addStageGradient(const ShootingData& data, int k, double* gradient) const override;
  void evaluateConstraints(const ShootingData& data, const double* z, double* c) const override;
  void evaluateJacobian(const ShootingData& data, double* values) const override;
  void evaluateHessian(const ShootingData& data, double sigma, const double* lambda, double* values) const override;
  void rollout(ShootingData& data, double* z) const override;

  NmpcWeights weights_;
  std::vector<NodeReference> references_;
};

}  // namespace ferro::mpc
