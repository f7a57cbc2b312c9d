#pragma once
// The optimal-control problem the NMPC solves each cycle, as plain functions of the decision
// vector: objective, constraints and their exact first and second derivatives. No solver here;
// the Ipopt adapter (shooting_tnlp) only forwards to it, so every derivative is testable alone.
// What is shared with the transport problem (units, parameters, power and rate costs, the field
// cost's chain rule, the force's curvature) is ShootingProblem's; this adds its own costs.
//
// Multiple shooting over N control intervals of lengths h_k. Decision vector z, per interval k:
//   u_k (5 coil currents [A]) at 9k, then x_{k+1} = (p [mm], v [mm/s]) at 9k + 5.
// Constraints c_k = x_{k+1} − f_k(x_k, u_k) = 0 (4 per interval), x_0 given, with
//   f_k: p+ = p + pv v + pf (F(p, u) + d), v+ = vv v + vf (F(p, u) + d)
// the exact drag step of eq. (8) for the force held over h_k (DropletDynamics), F = k (B·∇)B.
// Cost: tracking of the time-parameterised reference at every node, deformation (axis and field
// magnitude, when the reference has one), power Σ R I² and current rate.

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
  /// Unit long axis wanted (axial).
  Vec2 axis = Vec2::UnitX();
  /// |B| that gives the wanted σ [mT].
  double field_mt = 0.0;
};

class NmpcProblem final : public ShootingProblem {
 public:
  static constexpr int kNu = kNumCoils;
  static constexpr int kNx = 4;
  static constexpr int kStage = kNu + kNx;

  /// The map must outlive the problem.
  NmpcProblem(const Rig& rig, const FieldMap& map, const NmpcSettings& settings);

  int jacobianNonZeros() const override;
  int hessianNonZeros() const override;
  void jacobianStructure(int* rows, int* cols) const override;
  void hessianStructure(int* rows, int* cols) const override;

  static int controlIndex(int k) { return kStage * k; }
  /// Index of x_k, k >= 1 (x_0 is a parameter).
  static int stateIndex(int k) { return kStage * (k - 1) + kNu; }

  // Parameters of one solve (and the disturbance and previous currents of ShootingProblem).
  /// Initial state in SI.
  void setInitialState(const Vec2& position_m, const Vec2& velocity_m_s) {
    setInitialDroplet(position_m, velocity_m_s);
  }
  /// Reference at node k = 0..N (node k is the start of interval k; node N the end).
  NodeReference& reference(int node) { return references_[static_cast<size_t>(node)]; }
  const NodeReference& reference(int node) const { return references_[static_cast<size_t>(node)]; }

 private:
  /// Deformation cost of interval k and its derivatives in b = B [mT].
  double deformationCost(const ActuationData& a, int k, Vec2* grad_b, Mat2* hess_b) const;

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
