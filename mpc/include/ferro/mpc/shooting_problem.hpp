#pragma once
// The problem base of the NMPCs: a multiple-shooting optimal-control problem on the coil
// currents whose states begin with the droplet's position and velocity, as the Ipopt adapter
// (ShootingTnlp) and the real-time solve (RealTimeShooting) see it.
//
// Split as Crocoddyl splits a model from its data. The problem is the model: the grid, the
// actuation, the rig's limits and the weights, and the parameters of the next solve (x_0, the
// disturbance, the previous currents; the references in the derived problems), set between
// solves; evaluating it changes nothing in it. What it computes at a point z lives in a
// ShootingData, one per evaluator: the Ipopt adapter keeps one, reused while Ipopt says that z
// has not changed (its new_x), and the real-time solve another for its rollouts.
//
// Layout of z, per interval k = 0..N-1: u_k (the 5 currents [A]) at stageSize() k, then the
// problem's slacks of the interval (slackSize(), e.g. how far a tolerance is exceeded), then the
// state x_{k+1} = (p [mm], v [mm/s], the problem's own states); x_0 is a parameter. (x_k and u_k
// are adjacent, so a stage's curvature is one dense block.) Constraints, rowSize() per interval:
// the dynamics (stateSize(), p and v rows first), then the interval's own rows (the stage rows,
// e.g. a soft bound with its slacks). Bounds: ± currentLimit() on the currents, the problem's
// slackBounds() on its slacks; the states are free.
//
// The costs every such problem has are written here once: power Σ R I² and current rate, each
// stage weighed by its interval's length, and the chain rule of a stage cost on the field
// B(p_k, u_k); with the curvature of the force in the dynamics (−Σ λ ∇²F).

#include <memory>
#include <string>
#include <vector>

#include "ferro/model/actuation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/types.hpp"
#include "ferro/mpc/shooting_grid.hpp"

namespace ferro::mpc {

// The problems' units: positions in mm and fields in mT keep Ipopt's numbers near 1; the
// parameters are set in SI.
constexpr double kMmPerM = 1e3;
constexpr double kMPerMm = 1e-3;
constexpr double kMtPerT = 1e3;
/// A variable bound beyond Ipopt's nlp_upper_bound_inf (1e19): no bound.
constexpr double kNoBound = 2e19;

/// What a problem computed at the point it was last evaluated at: the actuation of every
/// interval at (p_k, u_k), and what a derived problem adds (Crocoddyl's Data).
class ShootingData {
 public:
  ShootingData(int intervals, int variables)
      : actuation(static_cast<size_t>(intervals)), z_(static_cast<size_t>(variables), 0.0) {}
  virtual ~ShootingData() = default;

  std::vector<ActuationData> actuation;

  /// Forgets the point: the next evaluation computes afresh (after the parameters changed).
  void invalidate() { order_ = -1; }

 private:
  friend class ShootingProblem;
  /// The derivative order held for that point; -1: none.
  int order_ = -1;
  /// That point.
  std::vector<double> z_;
};

class ShootingProblem {
 public:
  virtual ~ShootingProblem();

  int intervals() const { return grid_.intervals(); }
  int stateSize() const { return state_size_; }
  int slackSize() const { return slack_size_; }
  int stageSize() const { return kNumCoils + slack_size_ + state_size_; }
  int rowSize() const { return state_size_ + stage_rows_; }
  int variableCount() const { return stageSize() * intervals(); }
  int constraintCount() const { return rowSize() * intervals(); }
  int controlOffset(int k) const { return stageSize() * k; }
  int slackOffset(int k) const { return stageSize() * k + kNumCoils; }
  /// Offset of x_k, k >= 1.
  int stateOffset(int k) const { return stageSize() * (k - 1) + kNumCoils + slack_size_; }
  /// Row of interval k's first dynamics row; its own rows follow the stateSize() of them.
  int rowOffset(int k) const { return rowSize() * k; }
  /// The bounds of every variable (the states free: ±kNoBound).
  void variableBounds(double* lower, double* upper) const;

  const ShootingGrid& grid() const { return grid_; }
  double stepLength(int k) const { return grid_.step(k); }
  double currentLimit() const { return limit_; }
  const Actuation& actuation() const { return actuation_; }

  // Parameters of the next solve (SI).
  void setDisturbance(const Vec2& force_n) { disturbance_n_ = force_n; }
  /// The droplet's mobility and drag as multiples of the rig file's (Estimate's gains).
  void setDropletGains(double mobility_gain, double drag_gain);
  /// The currents applied in the interval before u_0 (for the rate cost).
  void setPreviousCurrents(const Currents& currents) { previous_currents_ = currents; }

  virtual int jacobianNonZeros() const = 0;
  virtual int hessianNonZeros() const = 0;
  virtual void jacobianStructure(int* rows, int* cols) const = 0;
  /// Lower triangle of the Lagrangian Hessian σ ∇²J + Σ λ ∇²c.
  virtual void hessianStructure(int* rows, int* cols) const = 0;

  /// A data sized for this problem; the only allocation of its evaluations.
  virtual std::unique_ptr<ShootingData> createData() const;

  // Evaluations at z into `data`. With new_z false, z is the point `data` was last evaluated at
  // (Ipopt's new_x), and what it holds for z is reused. With new_z true, z is compared with
  // that point: Ipopt also says new_x for the same values in a new vector (without the
  // comparison, 5 % more actuation work in the cold solves, measured with callgrind).
  double objective(ShootingData& data, const double* z, bool new_z) const;
  void objectiveGradient(ShootingData& data, const double* z, bool new_z, double* gradient) const;
  void constraints(ShootingData& data, const double* z, bool new_z, double* c) const;
  void jacobianValues(ShootingData& data, const double* z, bool new_z, double* values) const;
  void hessianValues(ShootingData& data, const double* z, bool new_z, double objective_factor, const double* lambda,
                     double* values) const;
  /// Overwrites the states in z with the model's rollout of its controls from x_0; `data` is the
  /// scratch (it holds no point afterwards).
  void rolloutStates(ShootingData& data, double* z) const;

  // The same on the problem's own data, every z taken as a new point: for tests and one-off
  // evaluations.
  double objective(const double* z) { return objective(ownData(), z, true); }
  void objectiveGradient(const double* z, double* gradient) { objectiveGradient(ownData(), z, true, gradient); }
  void constraints(const double* z, double* c) { constraints(ownData(), z, true, c); }
  void jacobianValues(const double* z, double* values) { jacobianValues(ownData(), z, true, values); }
  void hessianValues(const double* z, double objective_factor, const double* lambda, double* values) {
    hessianValues(ownData(), z, true, objective_factor, lambda, values);
  }
  void rolloutStates(double* z) { rolloutStates(ownData(), z); }

 protected:
  /// The map must outlive the problem; `owner` names the problem in errors (ShootingGrid).
  /// `power_per_w` and `current_rate_per_a2` weigh the shared costs (NmpcWeights).
  ShootingProblem(const Rig& rig, const FieldMap& map, const std::vector<double>& steps_s, int state_size,
                  double power_per_w, double current_rate_per_a2, const std::string& owner, int slack_size = 0,
                  int stage_rows = 0);

  /// Sets the droplet's part of x_0 (SI).
  void setInitialDroplet(const Vec2& position_m, const Vec2& velocity_m_s);
  Vec2 positionMm(const double* z, int k) const;
  Vec2 velocityMmS(const double* z, int k) const;
  const Vec2& disturbance() const { return disturbance_n_; }
  double nodeWeight(int k) const { return grid_.nodeWeight(k); }
  double intervalWeight(int k) const { return grid_.intervalWeight(k); }

  /// The droplet's exact drag step over interval k from (p, v) [mm, mm/s] under `force_n`.
  void dragStep(int k, const Vec2& p, const Vec2& v, const Vec2& force_n, Vec2& p_next, Vec2& v_next) const;
  /// m_r of interval k: the dynamics' curvature is Σ λ ∇²c = −Σ_r m_r ∇²F_r, F [N] the force
  /// held over the interval and `lambda` all multipliers.
  Vec2 forceMultipliers(int k, const double* lambda) const;
  /// σ times the diagonal the power and rate costs put on u_k's block, and their coupling of
  /// u_k and u_{k-1}.
  double controlCurvature(int k, double sigma) const;
  double rateCoupling(double sigma) const { return -sigma * 2.0 * current_rate_per_a2_; }

  /// A stage cost c(β) of interval k on β = B(p_k, u_k) [mT], with its gradient g in β, added
  /// through B to u_k and (k >= 1) p_k.
  void addFieldCostGradient(const ActuationData& a, int k, const Vec2& g, double* gradient) const;
  /// Its curvature, scaled by `scale` (σ and the time weight), into the lower blocks of a stage
  /// Hessian: uu = (u_k, u_k), up = (u_k, p_k), pp = (p_k, p_k), with h the Hessian of c in β.
  template <class Uu, class Up, class Pp>
  static void addFieldCostCurvature(const ActuationData& a, const Vec2& g, const Mat2& h, double scale, Uu&& uu,
                                    Up&& up, Pp&& pp) {
    const Mat2x5 beta_du = kMtPerT * a.jet.b;
    uu += scale * beta_du.transpose() * h * beta_du;
    // β [mT] over p [mm]: the two unit factors cancel.
    Mat2x5 cross = a.jb.transpose() * h * beta_du;  // (p_c, u_i)
    Mat2 ppd = a.jb.transpose() * h * a.jb;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) cross.row(c) += g(r) * a.jet.d1[static_cast<size_t>(c)].row(r);
      ppd += g(r) * kMPerMm * a.d2b_dp2[static_cast<size_t>(r)];
    }
    up += scale * cross.transpose();
    pp += scale * ppd;
  }
  /// −Σ_r m_r ∇²F_r (forceMultipliers) into the same blocks; F in N, p in mm.
  template <class Uu, class Up, class Pp>
  static void addForceCurvature(const ActuationData& a, const Vec2& m, Uu&& uu, Up&& up, Pp&& pp) {
    for (int r = 0; r < 2; ++r) {
      const double mult = -m(r);
      const auto rr = static_cast<size_t>(r);
      uu += mult * a.d2f_di2[rr];
      up += mult * kMPerMm * a.d2f_dp_di[rr].transpose();
      pp += mult * kMPerMm * kMPerMm * a.d2f_dp2[rr];
    }
  }

 private:
  /// Brings `data` to `order` at z: the actuation of every interval, then what the problem
  /// adds (evaluateStage), unless it holds z to that order already.
  void evaluate(ShootingData& data, const double* z, bool new_z, int order) const;
  ShootingData& ownData();

  // What a derived problem adds. The stage hooks see `data` evaluated at z to the order needed.
  /// Interval k beyond its actuation (data.actuation[k] is evaluated).
  virtual void evaluateStage(ShootingData& data, const double* z, int k, int order) const;
  /// The node costs, summed.
  virtual double nodeCost(const ShootingData& data, const double* z) const = 0;
  /// Adds interval k's own stage cost, before its time weight.
  virtual void addStageCost(const ShootingData& data, int k, double& stage) const = 0;
  virtual void addNodeGradient(const ShootingData& data, const double* z, double* gradient) const = 0;
  virtual void addStageGradient(const ShootingData& data, int k, double* gradient) const = 0;
  virtual void evaluateConstraints(const ShootingData& data, const double* z, double* c) const = 0;
  virtual void evaluateJacobian(const ShootingData& data, double* values) const = 0;
  virtual void evaluateHessian(const ShootingData& data, double sigma, const double* lambda, double* values) const = 0;
  virtual void rollout(ShootingData& data, double* z) const = 0;
  /// The bounds of one interval's slacks (slackSize() of each); only called when there are some.
  virtual void slackBounds(double* lower, double* upper) const;

  Actuation actuation_;
  ShootingGrid grid_;
  double nominal_force_coefficient_;
  double nominal_drag_n_s_per_m_;
  int state_size_;
  int slack_size_;
  int stage_rows_;
  double limit_;
  double resistance_ohm_;
  double power_per_w_;
  double current_rate_per_a2_;
  Vec2 initial_position_mm_ = Vec2::Zero();
  Vec2 initial_velocity_mm_s_ = Vec2::Zero();
  Vec2 disturbance_n_ = Vec2::Zero();
  Currents previous_currents_ = Currents::Zero();
  std::unique_ptr<ShootingData> own_data_;
};

}  // namespace ferro::mpc
