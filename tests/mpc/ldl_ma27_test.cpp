// The LDLᵀ behind Ipopt's MA27 interface: solutions, inertia, singularity and bad input against
// dense Eigen, driven through the same calls Ipopt makes; and the NMPC solves alike with it
// and with MUMPS.

#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "../../mpc/src/ldl_ma27.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/mpc/nmpc.hpp"

namespace ferro::mpc {
namespace {

/// A KKT-shaped symmetric matrix [H Jᵀ; J 0] handed over as Ipopt does: lower-triangle
/// triplets, 1-based, with a duplicate entry to be summed.
struct Kkt {
  int primal = 0, dual = 0;
  Eigen::MatrixXd dense;
  std::vector<ipfint> irn, icn;
  std::vector<double> values;
};

Kkt randomKkt(int primal, int dual, unsigned seed, double hessian_shift) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = primal + dual;
  Kkt k;
  k.primal = primal;
  k.dual = dual;
  k.dense = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(primal, primal);
  for (int i = 0; i < primal; ++i) {
    for (int j = std::max(0, i - 2); j <= i; ++j) h(i, j) = h(j, i) = u(rng);
    h(i, i) += hessian_shift;
  }
  k.dense.topLeftCorner(primal, primal) = h;
  for (int r = 0; r < dual; ++r) {
    // Constraint r touches a few neighbouring primal variables, as a dynamics stage does.
    for (int j = 2 * r; j < std::min(primal, 2 * r + 4); ++j) {
      const double v = u(rng) + (j == 2 * r + 3 ? 2.0 : 0.0);
      k.dense(primal + r, j) = k.dense(j, primal + r) = v;
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      if (k.dense(i, j) == 0.0 && i != j) continue;
      k.irn.push_back(i + 1);
      k.icn.push_back(j + 1);
      k.values.push_back(k.dense(i, j));
    }
  }
  // Split the first diagonal entry in two triplets: duplicates must be summed.
  k.irn.push_back(1);
  k.icn.push_back(1);
  k.values[0] -= 0.25;
  k.values.push_back(0.25);
  return k;
}

struct Factorised {
  ipfint flag = 0;
  ipfint negative = 0;
  std::vector<ipfint> iw, ikeep;
  std::vector<double> a;
  ipfint n = 0, la = 0, liw = 0, nsteps = 0, maxfrt = 0;
  ipfint icntl[30];
  double cntl[5];
};

/// Analysis, then factorisation, with workspaces sized as Ipopt sizes them.
Factorised factorise(const Kkt& k) {
  Factorised f;
  f.n = k.primal + k.dual;
  ipfint nz = static_cast<ipfint>(k.values.size());
  ferro_ldl_ma27id(f.icntl, f.cntl);
  const LdlScope scope(k.primal);
  f.ikeep.assign(static_cast<size_t>(3 * f.n), 0);
  ipfint liw_tmp = 2 * (2 * nz + 3 * f.n + 1);
  std::vector<ipfint> iw_tmp(static_cast<size_t>(liw_tmp)), iw1(static_cast<size_t>(2 * f.n));
  ipfint iflag = 0, info[20];
  double ops = 0.0;
  ferro_ldl_ma27ad(&f.n, &nz, k.irn.data(), k.icn.data(), iw_tmp.data(), &liw_tmp, f.ikeep.data(), iw1.data(),
                   &f.nsteps, &iflag, f.icntl, f.cntl, info, &ops);
  f.flag = info[0];
  if (f.flag != 0) return f;
  f.liw = info[5];
  f.la = std::max(nz, info[4]);
  f.iw.assign(static_cast<size_t>(f.liw), 0);
  f.a.assign(static_cast<size_t>(f.la), 0.0);
  std::copy(k.values.begin(), k.values.end(), f.a.begin());
  ferro_ldl_ma27bd(&f.n, &nz, k.irn.data(), k.icn.data(), f.a.data(), &f.la, f.iw.data(), &f.liw, f.ikeep.data(),
                   &f.nsteps, &f.maxfrt, iw1.data(), f.icntl, f.cntl, info);
  f.flag = info[0];
  f.negative = info[14];
  return f;
}

Eigen::VectorXd solve(Factorised& f, const Eigen::VectorXd& b) {
  Eigen::VectorXd x = b;
  std::vector<double> w(static_cast<size_t>(f.maxfrt));
  std::vector<ipfint> iw1(static_cast<size_t>(f.nsteps));
  ferro_ldl_ma27cd(&f.n, f.a.data(), &f.la, f.iw.data(), &f.liw, w.data(), &f.maxfrt, x.data(), iw1.data(), &f.nsteps,
                   f.icntl, f.cntl);
  return x;
}

int negativeEigenvalues(const Eigen::MatrixXd& m) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues();
  return static_cast<int>((ev.array() < 0.0).count());
}

TEST(LdlMa27Test, SolvesAKktSystemLikeADenseSolver) {
  const Kkt k = randomKkt(12, 5, 3, 4.0);
  Factorised f = factorise(k);
  ASSERT_EQ(f.flag, 0);
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  Eigen::VectorXd b(k.primal + k.dual);
  for (int i = 0; i < b.size(); ++i) b(i) = normal(rng);
  const Eigen::VectorXd x = solve(f, b);
  const Eigen::VectorXd expected = k.dense.fullPivLu().solve(b);
  EXPECT_LT((x - expected).norm(), 1e-10 * expected.norm());
  // The factors survive for further right-hand sides.
  EXPECT_LT((solve(f, 2.0 * b) - 2.0 * expected).norm(), 1e-10 * expected.norm());
}

TEST(LdlMa27Test, ReportsTheInertiaIpoptNeeds) {
  for (const double shift : {4.0, 0.3, -0.8}) {
    const Kkt k = randomKkt(10, 4, 5, shift);
    const Factorised f = factorise(k);
    if (f.flag != 0) continue;  // a tiny pivot is reported as singular instead, which is allowed
    EXPECT_EQ(f.negative, negativeEigenvalues(k.dense)) << "shift " << shift;
  }
  // With a positive definite H the inertia is exactly (primal, dual): what Ipopt accepts.
  const Kkt pd = randomKkt(10, 4, 5, 6.0);
  const Factorised f = factorise(pd);
  ASSERT_EQ(f.flag, 0);
  EXPECT_EQ(f.negative, 4);
}

TEST(LdlMa27Test, ASingularMatrixIsReportedAsSuch) {
  Kkt k = randomKkt(6, 2, 7, 4.0);
  // A constraint row of zeros makes the matrix singular.
  for (std::size_t e = 0; e < k.values.size(); ++e) {
    if (k.irn[e] == 7 || k.icn[e] == 7) k.values[e] = 0.0;
  }
  EXPECT_EQ(factorise(k).flag, 3);
}

TEST(LdlMa27Test, AnIndexOutOfRangeIsAnError) {
  Kkt k = randomKkt(6, 2, 7, 4.0);
  k.irn.back() = 99;
  EXPECT_EQ(factorise(k).flag, 1);
}

TEST(LdlMa27Test, TheNmpcSolvesAlikeWithLdlAndWithMumps) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  // A well-posed case (the paper's circle, tangential axis): the problem has one local
  // optimum per field sign near the start, so both solvers must find it. (Near saturation,
  // different iteration paths may end in different local optima.)
  const std::shared_ptr<const control::Path> path(control::makeCircle(Vec2::Zero(), 0.0132, 0.2, 0.0, 0.0));
  control::DeformationSpec spec;
  spec.mode = control::DeformationMode::kTangential;
  spec.sigma = 2.0;
  NmpcSettings with_ldl, with_mumps;
  with_mumps.linear_solver = "mumps";
  // Both solve to convergence: with the cycle's budget the outcome would depend on the load.
  with_ldl.time_budget_s = with_mumps.time_budget_s = 10.0;
  Nmpc a(rig, map, control::Reference(path, spec), with_ldl);
  Nmpc b(rig, map, control::Reference(path, spec), with_mumps);
  Estimate e;
  e.droplet_position = path->sample(0.0).position + Vec2(3e-4, -2e-4);
  e.droplet_velocity = Vec2(1e-3, 0.0);
  for (int k = 0; k < 5; ++k) {
    e.t_s = k * rig.cycle_s;
    const Currents ia = a.step(e, e.t_s).currents;
    const Currents ib = b.step(e, e.t_s).currents;
    // I and −I give the same force and shape: the two may sit on either branch.
    const double apart = std::min((ia - ib).cwiseAbs().maxCoeff(), (ia + ib).cwiseAbs().maxCoeff());
    EXPECT_LT(apart, 1e-3) << "cycle " << k << ": " << ia.transpose() << " vs " << ib.transpose();
  }
}

}  // namespace
}  // namespace ferro::mpc
