#pragma once
// A number that carries its gradient and Hessian with respect to N inputs (forward-mode
// automatic differentiation to second order). The contact model is a long composition of
// square roots, ratios and a softplus; writing it once over this type gives its exact first
// and second derivatives for the NMPC without a hand-derived chain rule per step.

#include <cmath>

#include <Eigen/Core>

namespace ferro {

template <int N>
struct SecondOrderDual {
  using Gradient = Eigen::Matrix<double, N, 1>;
  using Hessian = Eigen::Matrix<double, N, N>;

  double value = 0.0;
  Gradient gradient = Gradient::Zero();
  Hessian hessian = Hessian::Zero();

  SecondOrderDual() = default;
  /// A constant.
  SecondOrderDual(double v) : value(v) {}  // NOLINT: constants mix freely with duals

  /// Input i of the N, with value v.
  static SecondOrderDual input(int i, double v) {
    SecondOrderDual x(v);
    x.gradient(i) = 1.0;
    return x;
  }

  /// f(x) for a scalar function with f, f', f'' evaluated at x.value.
  SecondOrderDual chain(double f, double df, double d2f) const {
    SecondOrderDual y(f);
    y.gradient = df * gradient;
    y.hessian = df * hessian + d2f * gradient * gradient.transpose();
    return y;
  }
};

template <int N>
SecondOrderDual<N> operator+(const SecondOrderDual<N>& a, const SecondOrderDual<N>& b) {
  SecondOrderDual<N> y(a.value + b.value);
  y.gradient = a.gradient + b.gradient;
  y.hessian = a.hessian + b.hessian;
  return y;
}

template <int N>
SecondOrderDual<N> operator-(const SecondOrderDual<N>& a, const SecondOrderDual<N>& b) {
  SecondOrderDual<N> y(a.value - b.value);
  y.gradient = a.gradient - b.gradient;
  y.hessian = a.hessian - b.hessian;
  return y;
}

template <int N>
SecondOrderDual<N> operator-(const SecondOrderDual<N>& a) {
  SecondOrderDual<N> y(-a.value);
  y.gradient = -a.gradient;
  y.hessian = -a.hessian;
  return y;
}

template <int N>
SecondOrderDual<N> operator*(const SecondOrderDual<N>& a, const SecondOrderDual<N>& b) {
  SecondOrderDual<N> y(a.value * b.value);
  y.gradient = a.value * b.gradient + b.value * a.gradient;
  const typename SecondOrderDual<N>::Hessian cross = a.gradient * b.gradient.transpose();
  y.hessian = a.value * b.hessian + b.value * a.hessian + cross + cross.transpose();
  return y;
}

template <int N>
SecondOrderDual<N> operator*(double a, const SecondOrderDual<N>& b) {
  SecondOrderDual<N> y(a * b.value);
  y.gradient = a * b.gradient;
  y.hessian = a * b.hessian;
  return y;
}

template <int N>
SecondOrderDual<N> operator*(const SecondOrderDual<N>& a, double b) {
  return b * a;
}

template <int N>
SecondOrderDual<N> operator+(const SecondOrderDual<N>& a, double b) {
  SecondOrderDual<N> y = a;
  y.value += b;
  return y;
}

template <int N>
SecondOrderDual<N> operator+(double a, const SecondOrderDual<N>& b) {
  return b + a;
}

template <int N>
SecondOrderDual<N> operator-(const SecondOrderDual<N>& a, double b) {
  return a + (-b);
}

template <int N>
SecondOrderDual<N> operator-(double a, const SecondOrderDual<N>& b) {
  return (-b) + a;
}

/// 1 / x.
template <int N>
SecondOrderDual<N> reciprocal(const SecondOrderDual<N>& x) {
  const double r = 1.0 / x.value;
  return x.chain(r, -r * r, 2.0 * r * r * r);
}

template <int N>
SecondOrderDual<N> operator/(const SecondOrderDual<N>& a, const SecondOrderDual<N>& b) {
  return a * reciprocal(b);
}

template <int N>
SecondOrderDual<N> operator/(const SecondOrderDual<N>& a, double b) {
  return (1.0 / b) * a;
}

template <int N>
SecondOrderDual<N> sqrt(const SecondOrderDual<N>& x) {
  const double s = std::sqrt(x.value);
  return x.chain(s, 0.5 / s, -0.25 / (s * x.value));
}

template <int N>
SecondOrderDual<N> tanh(const SecondOrderDual<N>& x) {
  const double t = std::tanh(x.value);
  const double d = 1.0 - t * t;
  return x.chain(t, d, -2.0 * t * d);
}

}  // namespace ferro
