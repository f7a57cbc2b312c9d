#pragma once
// The background brightness under a blob, from the pixels around it: a quadratic surface
// b(x, y) fitted by least squares, so that vignetting and a lighting gradient across the region
// do not bias the blob's weights. Samples that are far from the fit (the droplet, the ball, the
// dish rim reaching into the sampled band) are left out of a refit.

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace ferro::estimation {

class BackgroundSurface {
 public:
  /// Fits to the pixels of `image` (CV_32F) within `band_px` of its border (a band at least
  /// half the image's size takes every pixel), every `step_px`-th pixel in each direction.
  /// Each refit drops the samples that differ from the previous fit by more than
  /// `outlier_fraction` of it. NaN pixels (masked out by the caller) are no samples. False when
  /// too few samples are left.
  bool fit(const cv::Mat& image, int band_px, int refits, double outlier_fraction, int step_px = 1);

  /// The fitted brightness at pixel (x, y) of the fitted image.
  double at(double x, double y) const;
  /// The fitted brightness along row y, at pixels 0 .. cols - 1.
  void row(int y, int cols, float* out) const;

 private:
  using Coefficients = Eigen::Matrix<double, 6, 1>;
  /// The monomials at (x, y), in coordinates centred and scaled to about [-1, 1] for conditioning.
  Coefficients basis(double x, double y) const;
  bool solve(const cv::Mat& image, int band_px, int step_px, bool reject, double outlier_fraction);

  Coefficients coefficients_ = Coefficients::Zero();
  double centre_x_ = 0.0;
  double centre_y_ = 0.0;
  double scale_ = 1.0;
};

}  // namespace ferro::estimation
