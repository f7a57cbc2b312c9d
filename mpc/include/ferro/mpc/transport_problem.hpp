#pragma once
// The optimal-control problem of the transport NMPC (design §5): the tracking NMPC's droplet
// model with the ball added, pushed through the smooth contact of the deformed footprint, so
// that the optimiser chooses where the droplet goes, how it is turned and how hard it pushes.
//
// Multiple shooting over N intervals (ShootingProblem layout), per interval k:
//   u_k (5 currents [A]), then x_{k+1} = (p [mm], v [mm/s], b [mm]): droplet position and
//   velocity, ball position.
// The field B_k = B(p_k, u_k) is held over the interval, and with it the footprint (sigma from
// the deformation law at |B_k|, long axis along ±B_k; FieldContact). The contact force Fc is
// taken at the end of the interval, Fc_k = Fc(b_{k+1} - p_{k+1}, B_k): the ball's response time
// c_ball / k_contact (≈ 10 ms) is shorter than the intervals (20-60 ms), so the contact is
// stepped implicitly (backward Euler), which stays stable at any step. Constraints:
//   p+ = p + pv v + pf (F(p_k, u_k) + d - Fc_k),  v+ = vv v + vf (F(p_k, u_k) + d - Fc_k)
//     (the exact drag step of eq. (8), as in the tracking NMPC)
//   b+ = b + h_k / c_ball Fc_k  (the over-damped ball; its rolling friction is left out)
// Cost, per node (time-weighted like the tracking NMPC): the ball from its reference with a
// 2x2 weight (across and along the path), the droplet from a guide point and velocity, and per
// interval the field magnitude towards the one of push_sigma, a soft preference for the long
// axis across the path, power Σ R I², current rate and, while pushing, keeping in touch. The references and weights are parameters: the controller sets them for
// pushing or for approaching (TransportNmpc).

#include <vector>

#include "ferro/model/actuation.hpp"
#include "ferro/model/contact.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/mpc/shooting_grid.hpp"
#include "ferro/mpc/shooting_problem.hpp"
#include "ferro/mpc/transport_settings.hpp"

namespace ferro::mpc {

/// What the cost asks of one node, k = 1..N (and of the interval k - 1 that ends there).
struct TransportNodeReference {
  /// Unit tangent of the path there: interval k - 1's field is asked to be across it
  /// (TransportNmpcWeights::axis_across_path).
  Vec2 path_tangent = Vec2::UnitX();
  Vec2 ball_mm = Vec2::Zero();
  /// Symmetric positive semi-definite [1/mm²].
  Mat2 ball_weight = Mat2::Zero();
  Vec2 droplet_mm = Vec2::Zero();
  double droplet_weight = 0.0;
  Vec2 droplet_velocity_mm_s = Vec2::Zero();
  double velocity_weight = 0.0;
};

class TransportProblem final : public ShootingProblem {
 public:
  static constexpr int kNu = kNumCoils;
  static constexpr int kNx = 6;
  static constexpr int kStage = kNu + kNx;
  /// Local variables of one interval: x_k, u_k, x_{k+1}.
  static constexpr int kLocal = kNx + kNu + kNx;

  /// The map must outlive the problem. Throws std::invalid_argument for an empty grid or a
  /// non-positive step.
  TransportProblem(const Rig& rig, const FieldMap& map, const std::vector<double>& steps_s,
                   const TransportNmpcSettings& settings, double push_sigma);

  int intervals() const override { return grid_.intervals(); }
  int stateSize() const override { return kNx; }
  double stepLength(int k) const override { return grid_.step(k); }
  double currentLimit() const override { return limit_; }
  int jacobianNonZeros() const override;
  int hessianNonZeros() const override;

  static int controlIndex(int k) { return kStage * k; }
  static int stateIndex(int k) { return kStage * (k - 1) + kNu; }

  // Parameters of one solve (SI).
  void setInitialState(const Vec2& droplet_m, const Vec2& velocity_m_s, const Vec2& ball_m);
  void setDisturbance(const Vec2& force_n) { disturbance_n_ = force_n; }
  void setPreviousCurrents(const Currents& currents) { previous_currents_ = currents; }
  /// Node k = 1..N; the terminal weight adds to node N's ball weight.
  TransportNodeReference& reference(int node) { return references_[static_cast<size_t>(node)]; }
  const TransportNodeReference& reference(int node) const { return references_[static_cast<size_t>(node)]; }
  void setTerminalBallWeight(const Mat2& weight) { terminal_ball_weight_ = weight; }
  /// Weight of the contact-gap cost (TransportNmpcWeights::contact_gap_per_mm2); 0 = off.
  void setGapWeight(double per_mm2) { gap_weight_ = per_mm2; }

  const FieldContact& contact() const { return contact_; }
  const Actuation& actuation() const { return actuation_; }

  void rolloutStates(double* z) override;
  double objective(const double* z) override;
  void objectiveGradient(const double* z, double* gradient) override;
  void constraints(const double* z, double* c) override;
  void jacobianStructure(int* rows, int* cols) const override;
  void jacobianValues(const double* z, double* values) override;
  void hessianStructure(int* rows, int* cols) const override;
  void hessianValues(const double* z, double objective_factor, const double* lambda, double* values) override;

 private:
  using LocalVector = Eigen::Matrix<double, kLocal, 1>;
  using LocalMatrix = Eigen::Matrix<double, kLocal, kLocal>;
  using LocalJacobian = Eigen::Matrix<double, kNx, kLocal>;

  struct Stage {
    ActuationData actuation;
    FieldContactJet contact;
  };

  /// Evaluates the actuation at (p_k, u_k) and the contact at (b_{k+1} - p_{k+1}, B_k) of
  /// every interval to `order`, once per z.
  void evaluate(const double* z, int order);
  Vec2 positionMm(const double* z, int k) const;
  Vec2 velocityMmS(const double* z, int k) const;
  Vec2 ballMm(const double* z, int k) const;
  double nodeWeight(int k) const { return grid_.nodeWeight(k); }
  double intervalWeight(int k) const { return grid_.intervalWeight(k); }
  /// First local index that is a variable: x_0 is a parameter.
  static int firstLocal(int k) { return k == 0 ? kNx : 0; }
  /// Residual of interval k's dynamics.
  Eigen::Matrix<double, kNx, 1> residual(const double* z, int k) const;
  /// d residual_k / d (x_k, u_k, x_{k+1}).
  LocalJacobian localJacobian(int k) const;
  /// Field-magnitude cost of interval k and its derivatives in beta = B [mT].
  double fieldCost(int k, Vec2* grad_beta, Mat2* hess_beta) const;
  /// Contact-gap cost of interval k and its first and second derivatives in the gap [mm].
  double gapCost(int k, double* d1, double* d2) const;
  /// d (w = (q [m], B [T])) / d (x_k, u_k, x_{k+1}) of interval k.
  Eigen::Matrix<double, kFieldContactInputs, kLocal> contactInputJacobian(int k) const;
  /// The node cost's weight matrix on the ball at node k (time weight and terminal included).
  Mat2 ballWeight(int k) const;
  /// Solves interval k's implicit step for (p_{k+1}, b_{k+1}) given x_k and u_k (z holds them).
  void stepInterval(double* z, int k);

  Actuation actuation_;
  FieldContact contact_;
  TransportNmpcWeights weights_;
  ShootingGrid grid_;
  double limit_;
  double resistance_ohm_;
  /// |B| of push_sigma [mT].
  double push_field_mt_;
  /// h_k / c_ball [m/N].
  std::vector<double> ball_mobility_;
  std::vector<TransportNodeReference> references_;
  Mat2 terminal_ball_weight_ = Mat2::Zero();
  double gap_weight_ = 0.0;
  double gap_target_mm_;
  double gap_width_mm_;
  Vec2 initial_position_mm_ = Vec2::Zero();
  Vec2 initial_velocity_mm_s_ = Vec2::Zero();
  Vec2 initial_ball_mm_ = Vec2::Zero();
  Vec2 disturbance_n_ = Vec2::Zero();
  Currents previous_currents_ = Currents::Zero();

  std::vector<Stage> stage_;
  std::vector<double> cached_z_;
  int cached_order_ = -1;
};

}  // namespace ferro::mpc
