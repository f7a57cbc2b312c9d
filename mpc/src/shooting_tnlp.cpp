#include "shooting_tnlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ferro::mpc {

using Ipopt::Index;
using Ipopt::Number;

ShootingTnlp::ShootingTnlp(const ShootingProblem& problem) : problem_(problem), data_(problem.createData()) {
  start_.resize(problem.variableCount(), problem.constraintCount());
  solution_.resize(problem.variableCount(), problem.constraintCount());
}

bool ShootingTnlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) {
  n = problem_.variableCount();
  m = problem_.constraintCount();
  nnz_jac_g = problem_.jacobianNonZeros();
  nnz_h_lag = problem_.hessianNonZeros();
  index_style = C_STYLE;
  return true;
}

void ShootingTnlp::beginSolve() {
  // A new solve's first point is new whatever Ipopt says: the parameters have changed.
  data_->invalidate();
  timed_out_ = false;
  failing_ = fail_next_;
  fail_next_ = false;
  iterations_ = 0;
  trial_points_ = 0;
  regularized_ = 0;
  violation_ = std::numeric_limits<double>::infinity();
  last_callback_s_ = elapsedSeconds();
  longest_iteration_s_ = 0.0;
}

void ShootingTnlp::setBudget(BudgetMode mode, std::chrono::steady_clock::time_point started, double budget_s,
                             const WorkCost& cost) {
  mode_ = mode;
  started_ = started;
  budget_s_ = budget_s;
  cost_ = cost;
}

double ShootingTnlp::elapsedSeconds() const {
  if (mode_ == BudgetMode::kVirtual) return virtualSeconds();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

bool ShootingTnlp::get_bounds_info(Index, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) {
  problem_.variableBounds(x_l, x_u);
  std::fill(g_l, g_l + m, 0.0);
  std::fill(g_u, g_u + m, 0.0);
  return true;
}

bool ShootingTnlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                                      bool init_lambda, Number* lambda) {
  if (init_x) std::copy(start_.z.begin(), start_.z.begin() + n, x);
  if (init_z) {
    std::copy(start_.z_lower.begin(), start_.z_lower.begin() + n, z_L);
    std::copy(start_.z_upper.begin(), start_.z_upper.begin() + n, z_U);
  }
  if (init_lambda) {
    std::copy(start_.lambda.begin(), start_.lambda.begin() + m, lambda);
  }
  return true;
}

bool ShootingTnlp::eval_f(Index, const Number* x, bool new_x, Number& obj_value) {
  if (failing_) return false;
  obj_value = problem_.objective(*data_, x, new_x);
  return std::isfinite(obj_value);
}

bool ShootingTnlp::eval_grad_f(Index, const Number* x, bool new_x, Number* grad_f) {
  problem_.objectiveGradient(*data_, x, new_x, grad_f);
  return true;
}

bool ShootingTnlp::eval_g(Index, const Number* x, bool new_x, Index, Number* g) {
  if (failing_) return false;
  problem_.constraints(*data_, x, new_x, g);
  return true;
}

bool ShootingTnlp::eval_jac_g(Index, const Number* x, bool new_x, Index, Index, Index* iRow, Index* jCol,
                              Number* values) {
  if (values == nullptr) {
    problem_.jacobianStructure(iRow, jCol);
  } else {
    problem_.jacobianValues(*data_, x, new_x, values);
  }
  return true;
}

bool ShootingTnlp::eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number* lambda, bool,
                          Index, Index* iRow, Index* jCol, Number* values) {
  if (values == nullptr) {
    problem_.hessianStructure(iRow, jCol);
  } else {
    problem_.hessianValues(*data_, x, new_x, obj_factor, lambda, values);
  }
  return true;
}

void ShootingTnlp::finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                                     const Number* z_U, Index m, const Number* g, const Number* lambda, Number,
                                     const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  std::copy(x, x + n, solution_.z.begin());
  std::copy(z_L, z_L + n, solution_.z_lower.begin());
  std::copy(z_U, z_U + n, solution_.z_upper.begin());
  std::copy(lambda, lambda + m, solution_.lambda.begin());
  double worst = 0.0;
  for (Index j = 0; j < m; ++j) worst = std::max(worst, std::abs(g[j]));
  violation_ = std::isfinite(worst) ? worst : std::numeric_limits<double>::infinity();
}

bool ShootingTnlp::intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number,
                                         Number regularization_size, Number, Number, Index ls_trials,
                                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  iterations_ = iter;
  // Iteration 0 is the start: its trial count and regularisation are not an iteration's work.
  if (iter > 0) {
    trial_points_ += std::max<Index>(ls_trials, 1);
    regularized_ += regularization_size > 0.0 ? 1 : 0;
  }
  // Checked between iterations only: stopping when the next one would overrun keeps the solve
  // within its budget instead of one iteration past it. (The first interval, from beginSolve,
  // includes Ipopt's initialisation: a pessimistic first estimate.)
  const double now_s = elapsedSeconds();
  longest_iteration_s_ = std::max(longest_iteration_s_, now_s - last_callback_s_);
  last_callback_s_ = now_s;
  if (iter >= timeout_iteration_ || now_s + longest_iteration_s_ >= budget_s_) {
    timed_out_ = true;
    return false;
  }
  return true;
}

}  // namespace ferro::mpc
