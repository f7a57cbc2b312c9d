#include "ferro/estimation/ellipse_fit.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace ferro::estimation {
namespace {

constexpr std::size_t kMinPoints = 6;

}  // namespace

bool fitEllipse(const Vec2* points, std::size_t count, Ellipse& ellipse) {
  if (count < kMinPoints) return false;
  // Centred and scaled to unit RMS radius, so the scatter matrices are well conditioned.
  Vec2 mean = Vec2::Zero();
  for (std::size_t i = 0; i < count; ++i) mean += points[i];
  mean /= static_cast<double>(count);
  double spread = 0.0;
  for (std::size_t i = 0; i < count; ++i) spread += (points[i] - mean).squaredNorm();
  if (!(spread > 0.0)) return false;
  const double scale = 1.0 / std::sqrt(spread / static_cast<double>(count));

  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d s3 = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < count; ++i) {
    const Vec2 q = (points[i] - mean) * scale;
    const Eigen::Vector3d quadratic(q.x() * q.x(), q.x() * q.y(), q.y() * q.y());
    const Eigen::Vector3d linear(q.x(), q.y(), 1.0);
    s1 += quadratic * quadratic.transpose();
    s2 += quadratic * linear.transpose();
    s3 += linear * linear.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> s3_lu(s3);
  if (!s3_lu.isInvertible()) return false;
  const Eigen::Matrix3d t = -s3_lu.solve(s2.transpose());
  const Eigen::Matrix3d m = s1 + s2 * t;
  // Premultiplied by the inverse of the constraint matrix of 4AC - B² = 1.
  Eigen::Matrix3d reduced;
  reduced.row(0) = 0.5 * m.row(2);
  reduced.row(1) = -m.row(1);
  reduced.row(2) = 0.5 * m.row(0);
  const Eigen::EigenSolver<Eigen::Matrix3d> eigen(reduced);
  if (eigen.info() != Eigen::Success) return false;
  Eigen::Vector3d quadratic_part = Eigen::Vector3d::Zero();
  bool found = false;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d v = eigen.eigenvectors().col(k).real();
    if (4.0 * v(0) * v(2) - v(1) * v(1) > 0.0) {
      quadratic_part = v;
      found = true;
    }
  }
  if (!found) return false;
  // The eigenvector's sign is arbitrary; with A + C > 0 the smaller eigenvalue of the quadratic
  // form below is the longer axis.
  if (quadratic_part(0) + quadratic_part(2) < 0.0) quadratic_part = -quadratic_part;
  const Eigen::Vector3d linear_part = t * quadratic_part;

  // A x² + B xy + C y² + D x + E y + F = 0.
  const double a = quadratic_part(0), b = quadratic_part(1), c = quadratic_part(2);
  const double d = linear_part(0), e = linear_part(1), f = linear_part(2);
  Mat2 hessian;
  hessian << 2.0 * a, b, b, 2.0 * c;
  const Vec2 centre = hessian.inverse() * Vec2(-d, -e);
  const double at_centre = f + 0.5 * (d * centre.x() + e * centre.y());
  Mat2 form;
  form << a, 0.5 * b, 0.5 * b, c;
  const Eigen::SelfAdjointEigenSolver<Mat2> axes(form);
  // With a positive definite form the conic is negative inside, so it must be there at the centre.
  const double l0 = -at_centre / axes.eigenvalues()(0);
  const double l1 = -at_centre / axes.eigenvalues()(1);
  if (!(l0 > 0.0) || !(l1 > 0.0)) return false;
  ellipse.centre = mean + centre / scale;
  ellipse.semi_major = std::sqrt(l0) / scale;
  ellipse.semi_minor = std::sqrt(l1) / scale;
  ellipse.axis = axes.eigenvectors().col(0);
  return ellipse.centre.allFinite();
}

}  // namespace ferro::estimation
