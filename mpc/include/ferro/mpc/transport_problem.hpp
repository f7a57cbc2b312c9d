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
// axis across the path, power Σ R I², current rate and, while pushing, keeping in touch. The
// references and weights are parameters: the controller sets them for pushing or for
// approaching (TransportNmpc). What it shares with the tracking problem is ShootingProblem's;
// this adds the ball, the contact and its own costs.
//
// Clearance (issue 15): the objects of the scene other than the pushed one (parameters of a
// solve, held where the estimate has them over the horizon) and its obstacles (capsules, fixed
// at construction) are not in the dynamics; per interval k a smooth one-sided penalty
// w s² softplus((margin - gap) / s)² keeps (a) the droplet's footprint of B_k at p_{k+1} (the
// contact's) and (b) the pushed ball at b_{k+1} a margin from each of them. Without other
// objects and obstacles the problem is the one-ball problem, term for term.

#include <array>
#include <vector>

#include "ferro/model/actuation.hpp"
#include "ferro/model/contact.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/mpc/shooting_problem.hpp"
#include "ferro/mpc/transport_settings.hpp"

namespace ferro::mpc {

/// What the cost asks of one node, k = 1..N (and of the interval k - 1 that ends there).
struct TransportNodeReference {
  /// Unit direction the ball is pushed in there (the path's tangent, turned towards the path
  /// for a ball off it: BallTask::pushDirectionAt): interval k - 1's field is asked to be
  /// across it (TransportNmpcWeights::axis_across_path).
  Vec2 push_direction = Vec2::UnitX();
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

  /// The map must outlive the problem; the obstacles are copied. Throws std::invalid_argument
  /// for an empty grid, a non-positive step or clearance settings that cannot work.
  TransportProblem(const Rig& rig, const FieldMap& map, const std::vector<double>& steps_s,
                   const TransportNmpcSettings& settings, double push_sigma,
                   const std::vector<Obstacle>& obstacles = {});

  int jacobianNonZeros() const override;
  int hessianNonZeros() const override;
  void jacobianStructure(int* rows, int* cols) const override;
  void hessianStructure(int* rows, int* cols) const override;
  std::unique_ptr<ShootingData> createData() const override;

  static int controlIndex(int k) { return kStage * k; }
  static int stateIndex(int k) { return kStage * (k - 1) + kNu; }

  // Parameters of one solve (SI; and the disturbance and previous currents of ShootingProblem),
  // set between solves: a data evaluated at a point holds what it computed with the parameters
  // of then until it is invalidated (ShootingTnlp does at every solve).
  void setInitialState(const Vec2& droplet_m, const Vec2& velocity_m_s, const Vec2& ball_m);
  /// Node k = 1..N; the terminal weight adds to node N's ball weight.
  TransportNodeReference& reference(int node) { return references_[static_cast<size_t>(node)]; }
  const TransportNodeReference& reference(int node) const { return references_[static_cast<size_t>(node)]; }
  void setTerminalBallWeight(const Mat2& weight) { terminal_ball_weight_ = weight; }
  /// Weight of the contact-gap cost (TransportNmpcWeights::contact_gap_per_mm2); 0 = off.
  void setGapWeight(double per_mm2) { gap_weight_ = per_mm2; }
  /// Radius [m] and drag [N s/m] of the pushed object (the rig's ball's until set). Throws
  /// std::invalid_argument unless both are finite and > 0.
  void setPushedObject(double radius_m, double drag_n_s_per_m);
  /// The objects to keep clear of in the next solve: cleared, then added one by one (centre,
  /// radius [m]); at most kMaxObjects - 1 (the scene less the pushed one), else
  /// std::invalid_argument.
  void clearOtherObjects();
  void addOtherObject(const Vec2& center_m, double radius_m);
  int otherObjectCount() const { return other_count_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }

  const FieldContact& contact() const { return contact_; }

 private:
  using LocalVector = Eigen::Matrix<double, kLocal, 1>;
  using LocalMatrix = Eigen::Matrix<double, kLocal, kLocal>;
  using LocalJacobian = Eigen::Matrix<double, kNx, kLocal>;
  /// The data adds the contact at (b_{k+1} - p_{k+1}, B_k) of every interval.
  struct Data;

  Vec2 ballMm(const double* z, int k) const;
  /// First local index that is a variable: x_0 is a parameter.
  static int firstLocal(int k) { return k == 0 ? kNx : 0; }
  /// d residual_k / d (x_k, u_k, x_{k+1}).
  LocalJacobian localJacobian(const Data& data, int k) const;
  /// Field-magnitude cost of interval k and its derivatives in beta = B [mT].
  double fieldCost(const Data& data, int k, Vec2* grad_beta, Mat2* hess_beta) const;
  /// Contact-gap cost of interval k and its first and second derivatives in the gap [mm].
  double gapCost(const Data& data, int k, double* d1, double* d2) const;
  /// d (w = (q [m], B [T])) / d (x_k, u_k, x_{k+1}) of interval k.
  Eigen::Matrix<double, kFieldContactInputs, kLocal> contactInputJacobian(const Data& data, int k) const;
  /// d (w = (p_{k+1} [m], B_k [T])) / d (x_k, u_k, x_{k+1}): the clearance's inputs.
  Eigen::Matrix<double, kFieldContactInputs, kLocal> footprintInputJacobian(const Data& data, int k) const;
  /// There is something to keep clear of.
  bool hasClearance() const { return other_count_ > 0 || !obstacles_.empty(); }
  /// Interval k's clearance cost (before its time weight) into data, with its derivatives to
  /// `order`.
  void evaluateClearance(Data& data, const double* z, int k, int order) const;
  /// The node cost's weight matrix on the ball at node k (time weight and terminal included).
  Mat2 ballWeight(int k) const;
  /// Solves interval k's implicit step for (p_{k+1}, b_{k+1}) given x_k and u_k (z holds them).
  void stepInterval(Data& data, double* z, int k) const;

  void evaluateStage(ShootingData& data, const double* z, int k, int order) const override;
  double nodeCost(const ShootingData& data, const double* z) const override;
  void addStageCost(const ShootingData& data, int k, double& stage) const override;
  void addNodeGradient(const ShootingData& data, const double* z, double* gradient) const override;
  void addStageGradient(const ShootingData& data, int k, double* gradient) const override;
  void evaluateConstraints(const ShootingData& data, const double* z, double* c) const override;
  void evaluateJacobian(const ShootingData& data, double* values) const override;
  void evaluateHessian(const ShootingData& data, double sigma, const double* lambda, double* values) const override;
  void rollout(ShootingData& data, double* z) const override;

  FieldContact contact_;
  TransportNmpcWeights weights_;
  /// |B| of push_sigma [mT].
  double push_field_mt_;
  /// h_k / c_ball [m/N].
  std::vector<double> ball_mobility_;
  std::vector<TransportNodeReference> references_;
  Mat2 terminal_ball_weight_ = Mat2::Zero();
  double gap_weight_ = 0.0;
  double gap_target_mm_;
  double gap_width_mm_;
  Vec2 initial_ball_mm_ = Vec2::Zero();
  double pushed_radius_m_;
  /// What the clearance keeps clear of: the other objects (a disc is a capsule of zero length)
  /// and the obstacles.
  struct Disc {
    Vec2 center_m = Vec2::Zero();
    double radius_m = 0.0;
  };
  std::array<Disc, kMaxObjects - 1> others_{};
  int other_count_ = 0;
  /// Counts the changes of what the clearance depends on beyond its inputs (the other objects,
  /// the pushed radius), so that a data's clearance is recomputed after them.
  long clearance_version_ = 0;
  std::vector<Obstacle> obstacles_;
  double droplet_clearance_mm_, ball_clearance_mm_, clearance_width_mm_;
};

}  // namespace ferro::mpc
