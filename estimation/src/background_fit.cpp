#include "ferro/estimation/background_fit.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace ferro::estimation {
namespace {

/// Fewest samples for a well-posed six-coefficient fit, with room for noise.
constexpr int kMinSamples = 24;

}  // namespace

BackgroundSurface::Coefficients BackgroundSurface::basis(double x, double y) const {
  const double u = (x - centre_x_) * scale_;
  const double v = (y - centre_y_) * scale_;
  Coefficients m;
  m << 1.0, u, v, u * u, u * v, v * v;
  return m;
}

double BackgroundSurface::at(double x, double y) const { return coefficients_.dot(basis(x, y)); }

void BackgroundSurface::row(int y, int cols, float* out) const {
  // Along a row the surface is a quadratic in x: A + B x + C x².
  const Coefficients& c = coefficients_;
  const double v = (y - centre_y_) * scale_;
  const double s = scale_;
  const double linear = c(1) + c(4) * v;
  const double a = c(0) + c(2) * v + c(5) * v * v - linear * s * centre_x_ + c(3) * s * s * centre_x_ * centre_x_;
  const float b = static_cast<float>(linear * s - 2.0 * c(3) * s * s * centre_x_);
  const float q = static_cast<float>(c(3) * s * s);
  const float af = static_cast<float>(a);
  for (int x = 0; x < cols; ++x) {
    const float xf = static_cast<float>(x);
    out[x] = af + xf * (b + q * xf);
  }
}

bool BackgroundSurface::fit(const cv::Mat& image, int band_px, int refits, double outlier_fraction, int step_px) {
  centre_x_ = 0.5 * (image.cols - 1);
  centre_y_ = 0.5 * (image.rows - 1);
  scale_ = 2.0 / std::max(std::max(image.cols, image.rows) - 1, 1);
  if (!solve(image, band_px, step_px, false, outlier_fraction)) return false;
  for (int i = 0; i < refits; ++i) {
    if (!solve(image, band_px, step_px, true, outlier_fraction)) return false;
  }
  return true;
}

bool BackgroundSurface::solve(const cv::Mat& image, int band_px, int step_px, bool reject, double outlier_fraction) {
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  Coefficients rhs = Coefficients::Zero();
  int samples = 0;
  const auto add = [&](int x, int y, double value) {
    // A sample the caller masked out (NaN: a pixel of something else in front of the floor).
    if (std::isnan(value)) return;
    const Coefficients m = basis(x, y);
    if (reject) {
      const double expected = coefficients_.dot(m);
      if (std::abs(value - expected) > outlier_fraction * std::abs(expected)) return;
    }
    // The lower triangle by hand: Eigen's rank update is built for large matrices.
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j <= i; ++j) normal(i, j) += m(i) * m(j);
    }
    rhs += value * m;
    ++samples;
  };
  const int left_end = std::min(band_px, image.cols);
  const int right_start = std::max(image.cols - band_px, left_end);
  for (int y = 0; y < image.rows; y += step_px) {
    const float* row = image.ptr<float>(y);
    if (y < band_px || y >= image.rows - band_px) {
      for (int x = 0; x < image.cols; x += step_px) add(x, y, row[x]);
      continue;
    }
    for (int x = 0; x < left_end; x += step_px) add(x, y, row[x]);
    for (int x = right_start; x < image.cols; x += step_px) add(x, y, row[x]);
  }
  if (samples < kMinSamples) return false;
  // LDLT reads only the lower triangle.
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(normal);
  if (ldlt.info() != Eigen::Success) return false;
  coefficients_ = ldlt.solve(rhs);
  return coefficients_.allFinite();
}

}  // namespace ferro::estimation
