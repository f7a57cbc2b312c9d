#pragma once
// Checks every ShootingProblem must pass, shared by the tracking and the transport problem's
// tests: its sparse derivatives assembled densely and compared with central differences, and
// its sparsity structures' consistency.

#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "ferro/mpc/shooting_problem.hpp"

namespace ferro::mpc::shooting_checks {

inline Eigen::MatrixXd denseJacobian(ShootingProblem& problem, const std::vector<double>& at) {
  const int nnz = problem.jacobianNonZeros();
  std::vector<int> rows(static_cast<size_t>(nnz)), cols(static_cast<size_t>(nnz));
  std::vector<double> values(static_cast<size_t>(nnz));
  problem.jacobianStructure(rows.data(), cols.data());
  problem.jacobianValues(at.data(), values.data());
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(problem.constraintCount(), problem.variableCount());
  for (int e = 0; e < nnz; ++e)
    j(rows[static_cast<size_t>(e)], cols[static_cast<size_t>(e)]) += values[static_cast<size_t>(e)];
  return j;
}

/// Dense Lagrangian Hessian from the sparse lower triangle.
inline Eigen::MatrixXd denseHessian(ShootingProblem& problem, const std::vector<double>& at, double sigma,
                                    const std::vector<double>& lambda) {
  const int nnz = problem.hessianNonZeros();
  std::vector<int> rows(static_cast<size_t>(nnz)), cols(static_cast<size_t>(nnz));
  std::vector<double> values(static_cast<size_t>(nnz));
  problem.hessianStructure(rows.data(), cols.data());
  problem.hessianValues(at.data(), sigma, lambda.data(), values.data());
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(problem.variableCount(), problem.variableCount());
  for (int e = 0; e < nnz; ++e) {
    const auto r = rows[static_cast<size_t>(e)], c = cols[static_cast<size_t>(e)];
    h(r, c) += values[static_cast<size_t>(e)];
    if (r != c) h(c, r) += values[static_cast<size_t>(e)];
  }
  return h;
}

inline Eigen::VectorXd lagrangianGradient(ShootingProblem& problem, const std::vector<double>& at, double sigma,
                                          const std::vector<double>& lambda) {
  const int n = problem.variableCount();
  std::vector<double> g(static_cast<size_t>(n));
  problem.objectiveGradient(at.data(), g.data());
  Eigen::VectorXd grad = sigma * Eigen::Map<Eigen::VectorXd>(g.data(), n);
  grad += denseJacobian(problem, at).transpose() *
          Eigen::Map<const Eigen::VectorXd>(lambda.data(), problem.constraintCount());
  return grad;
}

/// z with entry i moved by ±h.
inline std::pair<std::vector<double>, std::vector<double>> perturbed(const std::vector<double>& z, int i, double h) {
  std::vector<double> plus = z, minus = z;
  plus[static_cast<size_t>(i)] += h;
  minus[static_cast<size_t>(i)] -= h;
  return {plus, minus};
}

inline void expectGradientMatchesFiniteDifferences(ShootingProblem& problem, const std::vector<double>& z, double h,
                                                   double tolerance) {
  const int n = problem.variableCount();
  std::vector<double> g(static_cast<size_t>(n));
  problem.objectiveGradient(z.data(), g.data());
  for (int i = 0; i < n; ++i) {
    auto [plus, minus] = perturbed(z, i, h);
    const double fd = (problem.objective(plus.data()) - problem.objective(minus.data())) / (2 * h);
    EXPECT_NEAR(g[static_cast<size_t>(i)], fd, tolerance * (1.0 + std::abs(fd))) << "variable " << i;
  }
}

inline void expectJacobianMatchesFiniteDifferences(ShootingProblem& problem, const std::vector<double>& z, double h,
                                                   double tolerance) {
  const Eigen::MatrixXd jac = denseJacobian(problem, z);
  const int m = problem.constraintCount();
  std::vector<double> cp(static_cast<size_t>(m)), cm(static_cast<size_t>(m));
  for (int i = 0; i < problem.variableCount(); ++i) {
    auto [plus, minus] = perturbed(z, i, h);
    problem.constraints(plus.data(), cp.data());
    problem.constraints(minus.data(), cm.data());
    for (int j = 0; j < m; ++j) {
      const double fd = (cp[static_cast<size_t>(j)] - cm[static_cast<size_t>(j)]) / (2 * h);
      EXPECT_NEAR(jac(j, i), fd, tolerance * (1.0 + std::abs(fd))) << "constraint " << j << " variable " << i;
    }
  }
}

/// The Hessian against central differences of the Lagrangian's gradient.
inline void expectHessianMatchesFiniteDifferences(ShootingProblem& problem, const std::vector<double>& z,
                                                  const std::vector<double>& lambda, double sigma, double h,
                                                  double tolerance) {
  const Eigen::MatrixXd hess = denseHessian(problem, z, sigma, lambda);
  for (int i = 0; i < problem.variableCount(); ++i) {
    auto [plus, minus] = perturbed(z, i, h);
    const Eigen::VectorXd fd =
        (lagrangianGradient(problem, plus, sigma, lambda) - lagrangianGradient(problem, minus, sigma, lambda)) /
        (2 * h);
    for (int j = 0; j < problem.variableCount(); ++j) {
      EXPECT_NEAR(hess(j, i), fd(j), tolerance * (1.0 + std::abs(fd(j)))) << "entry " << j << ", " << i;
    }
  }
}

/// Hessian entries in the lower triangle only, no entry twice in either structure, all in range.
inline void expectConsistentStructures(const ShootingProblem& problem) {
  const int nnz = problem.hessianNonZeros();
  std::vector<int> rows(static_cast<size_t>(nnz)), cols(static_cast<size_t>(nnz));
  problem.hessianStructure(rows.data(), cols.data());
  std::set<std::pair<int, int>> seen;
  for (int e = 0; e < nnz; ++e) {
    EXPECT_GE(rows[static_cast<size_t>(e)], cols[static_cast<size_t>(e)]);
    EXPECT_LT(rows[static_cast<size_t>(e)], problem.variableCount());
    EXPECT_TRUE(seen.insert({rows[static_cast<size_t>(e)], cols[static_cast<size_t>(e)]}).second);
  }
  const int jnz = problem.jacobianNonZeros();
  std::vector<int> jr(static_cast<size_t>(jnz)), jc(static_cast<size_t>(jnz));
  problem.jacobianStructure(jr.data(), jc.data());
  std::set<std::pair<int, int>> jseen;
  for (int e = 0; e < jnz; ++e) {
    EXPECT_LT(jr[static_cast<size_t>(e)], problem.constraintCount());
    EXPECT_GE(jc[static_cast<size_t>(e)], 0);
    EXPECT_LT(jc[static_cast<size_t>(e)], problem.variableCount());
    EXPECT_TRUE(jseen.insert({jr[static_cast<size_t>(e)], jc[static_cast<size_t>(e)]}).second);
  }
}

}  // namespace ferro::mpc::shooting_checks
