#pragma once
// Ipopt's view of a ShootingProblem: bounds (on the currents only), starting point, forwarding
// of the evaluations into its own ShootingData (reused while Ipopt's new_x says the point has
// not changed), the budget (checked in intermediate_callback, because 3.11's
// max_cpu_time counts the process's CPU time; on the wall clock or on the modelled cost of the
// work done, see BudgetMode), the count of that work, and the hand-back of the solution.

#include <chrono>
#include <limits>
#include <memory>
#include <vector>

#include <IpTNLP.hpp>

#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/shooting_problem.hpp"

namespace ferro::mpc {

/// Primal-dual point of the NLP, sized once.
struct ShootingPoint {
  std::vector<double> z, z_lower, z_upper, lambda;
  void resize(int n, int m) {
    z.assign(static_cast<size_t>(n), 0.0);
    z_lower.assign(static_cast<size_t>(n), 0.0);
    z_upper.assign(static_cast<size_t>(n), 0.0);
    lambda.assign(static_cast<size_t>(m), 0.0);
  }
};

class ShootingTnlp final : public Ipopt::TNLP {
 public:
  /// The problem must outlive the adapter.
  explicit ShootingTnlp(const ShootingProblem& problem);

  /// Starting point of the next solve (its multipliers are read when Ipopt warm-starts).
  ShootingPoint& start() { return start_; }
  /// The next solve stops before an iteration that would likely end more than budget_s after
  /// `started`, counted on the clock of `mode` (virtual: `cost` of the work done).
  void setBudget(BudgetMode mode, std::chrono::steady_clock::time_point started, double budget_s, const WorkCost& cost);
  /// Treats reaching this iteration as running out of time (testing: a deterministic time-out).
  void setTimeoutIteration(int iteration) { timeout_iteration_ = iteration; }
  /// Forces the next solve to fail in the evaluations, for testing the fallback.
  void failNextSolve() { fail_next_ = true; }
  /// Resets the per-solve state; call before every solve (ReOptimizeTNLP skips get_nlp_info).
  void beginSolve();

  const ShootingPoint& solution() const { return solution_; }
  bool timedOut() const { return timed_out_; }
  int iterations() const { return iterations_; }
  /// Line-search trial points and regularised iterations of the last solve.
  int trialPoints() const { return trial_points_; }
  int regularized() const { return regularized_; }
  /// The modelled time of the last solve's work [s] (WorkCost), whichever clock it ran on.
  double virtualSeconds() const { return cost_.seconds(iterations_, trial_points_, regularized_); }
  double constraintViolation() const { return violation_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number d_norm,
                             Ipopt::Number regularization_size, Ipopt::Number alpha_du, Ipopt::Number alpha_pr,
                             Ipopt::Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  const ShootingProblem& problem_;
  /// What the problem computed at Ipopt's last point.
  std::unique_ptr<ShootingData> data_;
  ShootingPoint start_;
  ShootingPoint solution_;
  /// Seconds since the budget's start on its clock.
  double elapsedSeconds() const;

  BudgetMode mode_ = BudgetMode::kWall;
  std::chrono::steady_clock::time_point started_{};
  double budget_s_ = std::numeric_limits<double>::infinity();
  WorkCost cost_;
  /// The previous callback of this solve, and the longest iteration so far: the next iteration
  /// is started only if one as long as that still ends within the budget [s].
  double last_callback_s_ = 0.0;
  double longest_iteration_s_ = 0.0;
  int trial_points_ = 0;
  int regularized_ = 0;
  bool timed_out_ = false;
  bool fail_next_ = false;
  bool failing_ = false;
  int iterations_ = 0;
  int timeout_iteration_ = std::numeric_limits<int>::max();
  double violation_ = 0.0;
};

}  // namespace ferro::mpc
