#include "ferro/model/field_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <fmt/format.h>

#include "ferro/model/input_bounds.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Triplets = std::vector<Eigen::Triplet<double, int>>;

/// Gauss–Legendre nodes and weights on [0, 1] (Golub–Welsch).
struct Quadrature {
  Eigen::VectorXd nodes;
  Eigen::VectorXd weights;
};

Quadrature gaussLegendre(int n) {
  Eigen::MatrixXd jacobi = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) {
    const double beta = k / std::sqrt(4.0 * k * k - 1.0);
    jacobi(k, k - 1) = jacobi(k - 1, k) = beta;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jacobi);
  Quadrature q;
  q.nodes = (eig.eigenvalues().array() + 1.0) / 2.0;
  // Weights on [-1, 1] are 2 v0², halved for [0, 1].
  q.weights = eig.eigenvectors().row(0).transpose().array().square();
  return q;
}

/// Integrals over [0, intervals] of products of basis derivatives, in knot units:
/// g[a][b](j, l) = ∫ N_j^(a) N_l^(b) du.
using Gram = std::array<std::array<Eigen::MatrixXd, kMaxFieldOrder + 1>, kMaxFieldOrder + 1>;

Gram gramMatrices(int intervals) {
  const int count = intervals + kSplineDegree;
  // Products of two degree-5 pieces have degree 10: six nodes integrate them exactly.
  const Quadrature q = gaussLegendre(kSplineSupport);
  Gram g;
  for (auto& row : g) {
    for (auto& m : row) m = Eigen::MatrixXd::Zero(count, count);
  }
  SplineBasisValues basis;
  for (int k = 0; k < intervals; ++k) {
    for (int node = 0; node < q.nodes.size(); ++node) {
      splineBasis(q.nodes(node), kMaxFieldOrder, basis);
      const double w = q.weights(node);
      for (int a = 0; a <= kMaxFieldOrder; ++a) {
        for (int b = 0; b <= kMaxFieldOrder; ++b) {
          for (int r = 0; r < kSplineSupport; ++r) {
            for (int s = 0; s < kSplineSupport; ++s) {
              g[static_cast<size_t>(a)][static_cast<size_t>(b)](k + r, k + s) +=
                  w * basis[static_cast<size_t>(a)][static_cast<size_t>(r)] *
                  basis[static_cast<size_t>(b)][static_cast<size_t>(s)];
            }
          }
        }
      }
    }
  }
  return g;
}

void requireSettings(const FieldFitSettings& s) {
  if (!(s.knot_spacing_m > 0.0) || !std::isfinite(s.knot_spacing_m)) {
    throw std::invalid_argument("knot spacing must be positive and finite");
  }
  if (!(s.smoothness > 0.0) || !std::isfinite(s.smoothness)) {
    throw std::invalid_argument("smoothness must be positive and finite (it fills the rectangle where no sample is)");
  }
  if (!(s.curl_weight >= 0.0) || !std::isfinite(s.curl_weight)) {
    throw std::invalid_argument("curl weight must be non-negative and finite");
  }
  if (s.min_samples_per_coil < 1) throw std::invalid_argument("the minimum number of samples per coil must be >= 1");
}

void requireSample(const FieldSample& s, size_t index) {
  const std::string which = fmt::format("sample {}", index);
  if (s.coil < 0 || s.coil >= kNumCoils) {
    throw std::invalid_argument(fmt::format("{}: coil must be 0..{}, got {}", which, kNumCoils - 1, s.coil));
  }
  if (!s.position.allFinite() || !s.field_t.allFinite() || !std::isfinite(s.current_a)) {
    throw std::invalid_argument(which + ": position, current and field must be finite");
  }
  if (s.current_a == 0.0) throw std::invalid_argument(which + ": current must be non-zero (the fit is per ampere)");
}

/// A rectangle of whole knot intervals centred on the samples' bounding box.
SplineGrid coveringGrid(const std::vector<FieldSample>& samples, double spacing) {
  Vec2 lo = samples.front().position, hi = lo;
  for (const FieldSample& s : samples) {
    lo = lo.cwiseMin(s.position);
    hi = hi.cwiseMax(s.position);
  }
  // Counted in doubles first: a tiny spacing over a wide area overflows an int.
  const double along_x = std::max(1.0, std::ceil((hi.x() - lo.x()) / spacing));
  const double along_y = std::max(1.0, std::ceil((hi.y() - lo.y()) / spacing));
  if (along_x * along_y > static_cast<double>(bounds::kMaxFitCells)) {
    throw InputError(fmt::format(
        "a knot spacing of {:g} mm over the samples' {:g} x {:g} mm gives {:g} knot cells; at most {} are fitted (a "
        "wider spacing, or samples over a smaller area)",
        spacing * 1e3, (hi.x() - lo.x()) * 1e3, (hi.y() - lo.y()) * 1e3, along_x * along_y, bounds::kMaxFitCells));
  }
  SplineGrid grid;
  grid.spacing_m = spacing;
  grid.intervals_x = static_cast<int>(along_x);
  grid.intervals_y = static_cast<int>(along_y);
  grid.origin = (lo + hi) / 2.0 - spacing * Vec2(grid.intervals_x, grid.intervals_y) / 2.0;
  return grid;
}

/// The normal equations of one coil's fit, [bx; by] coefficients each x-major, lower triangle
/// only. The penalty and hence the sparsity pattern are the same for every coil, so both are
/// built, and CHOLMOD's symbolic analysis is done, once per fit.
class NormalEquations {
 public:
  NormalEquations(const SplineGrid& grid, const FieldFitSettings& settings) : grid_(grid), m_(grid.coefficientCount()) {
    penalty_ = penaltyMatrix(gramMatrices(grid.intervals_x), gramMatrices(grid.intervals_y), settings);
    normal_ = penalty_;
    cholesky_.analyzePattern(normal_);
  }

  Eigen::VectorXd solve(const std::vector<const FieldSample*>& samples) {
    double current_sq = 0.0;
    for (const FieldSample* s : samples) current_sq += s->current_a * s->current_a;
    const double cells = static_cast<double>(grid_.intervals_x) * grid_.intervals_y;
    // The penalty weights are per knot cell relative to the mean squared residual: N Ī² / cells.
    const double scale = current_sq / cells;
    std::transform(penalty_.valuePtr(), penalty_.valuePtr() + penalty_.nonZeros(), normal_.valuePtr(),
                   [scale](double v) { return scale * v; });

    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * m_);
    std::array<int, kSplineSupport * kSplineSupport> index{};
    std::array<double, kSplineSupport * kSplineSupport> phi{};
    for (const FieldSample* s : samples) {
      basisAt(s->position, index, phi);
      // Both components share the design row I φ; every pair it touches is in the penalty's stencil.
      const double i2 = s->current_a * s->current_a;
      for (size_t q = 0; q < phi.size(); ++q) {
        rhs(index[q]) += s->current_a * s->field_t.x() * phi[q];
        rhs(m_ + index[q]) += s->current_a * s->field_t.y() * phi[q];
        for (size_t r = 0; r < phi.size(); ++r) {
          if (index[r] > index[q]) continue;
          const double v = i2 * phi[q] * phi[r];
          normal_.coeffRef(index[q], index[r]) += v;
          normal_.coeffRef(m_ + index[q], m_ + index[r]) += v;
        }
      }
    }
    cholesky_.factorize(normal_);
    if (cholesky_.info() != Eigen::Success) {
      throw std::runtime_error("CHOLMOD could not factorise the fit's normal equations (not positive definite)");
    }
    Eigen::VectorXd solution = cholesky_.solve(rhs);
    if (cholesky_.info() != Eigen::Success || !solution.allFinite()) {
      throw std::runtime_error("CHOLMOD could not solve the fit's normal equations");
    }
    return solution;
  }

 private:
  void basisAt(const Vec2& p, std::array<int, kSplineSupport * kSplineSupport>& index,
               std::array<double, kSplineSupport * kSplineSupport>& phi) const {
    const double ux = std::clamp((p.x() - grid_.origin.x()) / grid_.spacing_m, 0.0, double(grid_.intervals_x));
    const double uy = std::clamp((p.y() - grid_.origin.y()) / grid_.spacing_m, 0.0, double(grid_.intervals_y));
    const int kx = std::min(static_cast<int>(ux), grid_.intervals_x - 1);
    const int ky = std::min(static_cast<int>(uy), grid_.intervals_y - 1);
    SplineBasisValues bx, by;
    splineBasis(ux - kx, 0, bx);
    splineBasis(uy - ky, 0, by);
    for (int a = 0; a < kSplineSupport; ++a) {
      for (int b = 0; b < kSplineSupport; ++b) {
        const size_t q = static_cast<size_t>(a * kSplineSupport + b);
        index[q] = (kx + a) * grid_.basisY() + ky + b;
        phi[q] = bx[0][static_cast<size_t>(a)] * by[0][static_cast<size_t>(b)];
      }
    }
  }

  /// The penalties in knot units (derivatives per knot interval, integrals over knot cells),
  /// with their weights, unscaled. Its pattern is the full stencil of basis pairs that share a
  /// knot cell, which holds every entry the data add.
  SparseMatrix penaltyMatrix(const Gram& gx, const Gram& gy, const FieldFitSettings& settings) const {
    const int ny = grid_.basisY();
    auto g = [](const Gram& gram, int a, int b) -> const Eigen::MatrixXd& {
      return gram[static_cast<size_t>(a)][static_cast<size_t>(b)];
    };
    Triplets triplets;
    // Basis functions more than a degree apart share no knot interval.
    for (int jx = 0; jx < grid_.basisX(); ++jx) {
      for (int lx = std::max(0, jx - kSplineDegree); lx <= std::min(grid_.basisX() - 1, jx + kSplineDegree); ++lx) {
        for (int jy = 0; jy < ny; ++jy) {
          for (int ly = std::max(0, jy - kSplineDegree); ly <= std::min(ny - 1, jy + kSplineDegree); ++ly) {
            const int row = jx * ny + jy, col = lx * ny + ly;
            // Σ_i C(3,i) (∂x^{3−i} ∂y^i)², the same for both components.
            const double third =
                g(gx, 3, 3)(jx, lx) * g(gy, 0, 0)(jy, ly) + 3.0 * g(gx, 2, 2)(jx, lx) * g(gy, 1, 1)(jy, ly) +
                3.0 * g(gx, 1, 1)(jx, lx) * g(gy, 2, 2)(jy, ly) + g(gx, 0, 0)(jx, lx) * g(gy, 3, 3)(jy, ly);
            // (∂x by − ∂y bx)²: the bx-bx and by-by parts and the cross term −2 ∂x by ∂y bx.
            const double bx_bx = g(gx, 0, 0)(jx, lx) * g(gy, 1, 1)(jy, ly);
            const double by_by = g(gx, 1, 1)(jx, lx) * g(gy, 0, 0)(jy, ly);
            const double by_bx = g(gx, 1, 0)(jx, lx) * g(gy, 0, 1)(jy, ly);
            if (row >= col) {
              triplets.emplace_back(row, col, settings.smoothness * third + settings.curl_weight * bx_bx);
              triplets.emplace_back(m_ + row, m_ + col, settings.smoothness * third + settings.curl_weight * by_by);
            }
            triplets.emplace_back(m_ + row, col, -settings.curl_weight * by_bx);
          }
        }
      }
    }
    SparseMatrix penalty(2 * m_, 2 * m_);
    penalty.setFromTriplets(triplets.begin(), triplets.end());
    return penalty;
  }

  const SplineGrid& grid_;
  const int m_;
  SparseMatrix penalty_;
  SparseMatrix normal_;
  Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> cholesky_;
};

}  // namespace

CalibratedFieldMap fitFieldMap(const std::vector<FieldSample>& samples, const FieldFitSettings& settings) {
  requireSettings(settings);
  if (samples.empty()) throw InputError("no samples to fit");
  std::array<std::vector<const FieldSample*>, kNumCoils> by_coil;
  for (size_t i = 0; i < samples.size(); ++i) {
    requireSample(samples[i], i);
    by_coil[static_cast<size_t>(samples[i].coil)].push_back(&samples[i]);
  }

  std::vector<ConvexPolygon> hulls;
  for (int c = 0; c < kNumCoils; ++c) {
    const auto& group = by_coil[static_cast<size_t>(c)];
    if (group.size() < static_cast<size_t>(settings.min_samples_per_coil)) {
      throw InputError(fmt::format("coil {} has {} samples; the fit needs at least {}", c + 1, group.size(),
                                   settings.min_samples_per_coil));
    }
    std::vector<Vec2> points;
    for (const FieldSample* s : group) points.push_back(s->position);
    try {
      hulls.push_back(ConvexPolygon::hull(std::move(points)));
    } catch (const std::invalid_argument& e) {
      // The hull's precondition is the data's problem here: these samples span no area.
      throw InputError(fmt::format("coil {}: {}", c + 1, e.what()));
    }
  }
  ConvexPolygon region = hulls.front();
  for (size_t c = 1; c < hulls.size(); ++c) {
    try {
      region = region.intersection(hulls[c]);
    } catch (const std::invalid_argument&) {
      throw InputError("the coils' measured regions do not overlap");
    }
  }

  const SplineGrid grid = coveringGrid(samples, settings.knot_spacing_m);
  NormalEquations normal(grid, settings);
  const int m = grid.coefficientCount();
  std::vector<FieldMatrix> coefficients(static_cast<size_t>(m), FieldMatrix::Zero());
  for (int c = 0; c < kNumCoils; ++c) {
    const Eigen::VectorXd x = normal.solve(by_coil[static_cast<size_t>(c)]);
    for (int j = 0; j < m; ++j) {
      coefficients[static_cast<size_t>(j)](0, c) = x(j);
      coefficients[static_cast<size_t>(j)](1, c) = x(m + j);
    }
  }
  return CalibratedFieldMap(grid, std::move(coefficients), std::move(region));
}

}  // namespace ferro
