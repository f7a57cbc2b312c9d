#pragma once
// The optimal-control problem the NMPC solves each cycle, as plain functions of the decision
// vector: objective, constraints and their exact first and second derivatives. No solver here;
// the Ipopt adapter (shooting_tnlp) only forwards to it, so every derivative is testable alone.
//
// Multiple shooting over N control intervals of lengths h_k. Decision vector z, per interval k:
//   u_k (5 coil currents [A]) at 9k, then x_{k+1} = (p [mm], v [mm/s]) at 9k + 5.
// Constraints c_k = x_{k+1} − f_k(x_k, u_k) = 0 (4 per interval), x_0 given, with
//   f_k: p+ = p + pv v + pf (F(p, u) + d), v+ = vv v + vf (F(p, u) + d)
// the exact drag step of eq. (8) for the force held over h_k (DropletDynamics), F = k (B·∇)B.
// Cost: tracking of the time-parameterised reference at every node, deformation (axis and field
// magnitude, when the reference has one), power Σ R I² and current rate.

#include <array>
#include <vector>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/shooting_grid.hpp"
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

  int intervals() const override { return grid_.intervals(); }
  int stateSize() const override { return kNx; }
  int jacobianNonZeros() const override;
  int hessianNonZeros() const override;
  double stepLength(int k) const override { return grid_.step(k); }
  double currentLimit() const override { return limit_; }

  static int controlIndex(int k) { return kStage * k; }
  /// Index of x_k, k >= 1 (x_0 is a parameter).
  static int stateIndex(int k) { return kStage * (k - 1) + kNu; }

  // Parameters of one solve.
  /// Initial state in SI.
  void setInitialState(const Vec2& position_m, const Vec2& velocity_m_s);
  void setDisturbance(const Vec2& force_n) { disturbance_n_ = force_n; }
  /// The currents applied in the interval before u_0 (for the rate cost).
  void setPreviousCurrents(const Currents& currents) { previous_currents_ = currents; }
  /// Reference at node k = 0..N (node k is the start of interval k; node N the end).
  NodeReference& reference(int node) { return references_[static_cast<size_t>(node)]; }
  const NodeReference& reference(int node) const { return references_[static_cast<size_t>(node)]; }

  /// Overwrites the states in z with the model's rollout of its controls from x_0.
  void rolloutStates(double* z) override;

  double objective(const double* z) override;
  void objectiveGradient(const double* z, double* gradient) override;
  void constraints(const double* z, double* c) override;
  void jacobianStructure(int* rows, int* cols) const override;
  void jacobianValues(const double* z, double* values) override;
  /// Lower triangle of the Lagrangian Hessian σ ∇²J + Σ λ ∇²c.
  void hessianStructure(int* rows, int* cols) const override;
  void hessianValues(const double* z, double objective_factor, const double* lambda, double* values) override;

 private:
  /// Evaluates the actuation at every interval's (p_k, u_k) to `order`, once per z.
  void evaluate(const double* z, int order);
  Vec2 positionMm(const double* z, int k) const;
  Vec2 velocityMmS(const double* z, int k) const;
  double nodeWeight(int k) const { return grid_.nodeWeight(k); }
  double intervalWeight(int k) const { return grid_.intervalWeight(k); }
  /// Deformation cost of interval k and its derivatives in b = B [mT].
  double deformationCost(int k, Vec2* grad_b, Mat2* hess_b) const;

  Actuation actuation_;
  NmpcWeights weights_;
  ShootingGrid grid_;
  double limit_;
  double resistance_ohm_;
  std::vector<NodeReference> references_;
  Vec2 initial_position_mm_ = Vec2::Zero();
  Vec2 initial_velocity_mm_s_ = Vec2::Zero();
  Vec2 disturbance_n_ = Vec2::Zero();
  Currents previous_currents_ = Currents::Zero();

  // Cache of the actuation at each interval for the last z.
  std::vector<ActuationData> stage_;
  std::vector<double> cached_z_;
  int cached_order_ = -1;
};

}  // namespace ferro::mpc
