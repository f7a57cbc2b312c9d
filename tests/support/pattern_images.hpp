#pragma once
// Synthetic images of a calibration chessboard seen by a pinhole camera with a known pose and
// lens (OpenCV's distortion model, ferro/model/lens.hpp): the ground truth of the camera
// registration's tests. Each pixel is supersampled through the lens's local Jacobian, then the
// image is blurred and given sensor noise, as a real camera's would be.

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "ferro/model/lens.hpp"

namespace ferro::testing {

struct ChessboardView {
  /// Inner corners along a row and a column, and the square's side [m].
  int columns = 9;
  int rows = 6;
  double square_m = 4e-3;
  /// Board -> camera (x right, y down, z along the optical axis): p_cam = rotation p_board + translation.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d(0.0, 0.0, 0.09);
};

/// The board's grey level at board coordinates (x, y) [m]: squares, a white margin one square
/// wide, and a mid-grey table beyond.
inline double chessboardShade(const ChessboardView& v, double x, double y) {
  const double half_x = 0.5 * (v.columns + 1) * v.square_m, half_y = 0.5 * (v.rows + 1) * v.square_m;
  if (std::abs(x) > half_x + v.square_m || std::abs(y) > half_y + v.square_m) return 0.5;
  if (std::abs(x) > half_x || std::abs(y) > half_y) return 0.95;
  const long i = static_cast<long>(std::floor((x + half_x) / v.square_m));
  const long j = static_cast<long>(std::floor((y + half_y) / v.square_m));
  return (i + j) % 2 == 0 ? 0.05 : 0.95;
}

/// Renders the view through `lens` into a width x height 8-bit grey image.
inline cv::Mat renderChessboard(const ChessboardView& view, const LensSettings& lens, int width, int height,
                                std::uint64_t seed, double blur_sigma_px = 0.6, double noise_grey = 2.0) {
  constexpr int kSamples = 4;
  const Eigen::Matrix3d to_board = view.rotation.transpose();
  const Eigen::Vector3d normal = view.rotation.col(2);
  const double plane = normal.dot(view.translation);
  cv::Mat shade(height, width, CV_32F);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      Vec2 ideal;
      if (!undistortPixel(lens, Vec2(x, y), ideal)) ideal = Vec2(x, y);
      Mat2 forward;
      distortPixel(lens, ideal, &forward);
      const Mat2 to_ideal = forward.inverse();
      double sum = 0.0;
      for (int i = 0; i < kSamples; ++i) {
        for (int j = 0; j < kSamples; ++j) {
          const Vec2 offset((j + 0.5) / kSamples - 0.5, (i + 0.5) / kSamples - 0.5);
          const Vec2 u = ideal + to_ideal * offset;
          const Eigen::Vector3d ray((u.x() - lens.principal_px.x()) / lens.focal_px.x(),
                                    (u.y() - lens.principal_px.y()) / lens.focal_px.y(), 1.0);
          const Eigen::Vector3d on_board = to_board * (plane / normal.dot(ray) * ray - view.translation);
          sum += chessboardShade(view, on_board.x(), on_board.y());
        }
      }
      shade.at<float>(y, x) = static_cast<float>(sum / (kSamples * kSamples));
    }
  }
  cv::Mat blurred;
  if (blur_sigma_px > 0.0) {
    cv::GaussianBlur(shade, blurred, cv::Size(0, 0), blur_sigma_px);
  } else {
    blurred = shade;
  }
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_grey);
  cv::Mat image;
  cv::Mat grey = blurred * 235.0 + noise + 10.0;
  grey.convertTo(image, CV_8U);
  return image;
}

/// A rotation about the camera's x, then y, then z axes [rad] (z last: the turn in the image).
inline Eigen::Matrix3d viewRotation(double about_x, double about_y, double about_z) {
  return (Eigen::AngleAxisd(about_z, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(about_y, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(about_x, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// The lens of the registration tests: a C-mount lens on the paper's 512 x 384 camera, ≈ 8 px
/// of barrel distortion at the corners and a slightly decentred element.
inline LensSettings typicalLens() {
  LensSettings lens;
  lens.focal_px = Vec2(820.0, 819.5);
  lens.principal_px = Vec2(259.0, 189.5);
  lens.distortion = {-0.21, 0.12, 6e-4, -4e-4, 0.0};
  return lens;
}

/// A registration's views of a 9 x 6 board of 4 mm squares: first the plane view, lying flat at
/// 90 mm, turned by `turn` [rad] in the image and moved by `offset` [m]; then fourteen views
/// tilted every way, near and far, four of them in the image's corners, for the lens.
inline std::vector<ChessboardView> registrationViews(double turn, const Vec2& offset) {
  constexpr double kDeg = M_PI / 180.0;
  std::vector<ChessboardView> views(1);
  views[0].rotation = viewRotation(0.0, 0.0, turn);
  views[0].translation = Eigen::Vector3d(offset.x(), offset.y(), 0.09);
  // {about x, about y, about z [deg], x and y offsets [mm], distance [mm]}
  const double tilts[][6] = {
      {20, 0, 5, 1.5, -0.75, 95},    {-20, 0, -8, -1.0, 0.5, 95},    {0, 22, 12, 0.5, -0.25, 100},
      {0, -22, -3, -2.0, 1.0, 100},  {15, 15, 30, 0.0, 0.0, 105},    {-15, 15, -25, 2.0, -1.0, 105},
      {15, -15, 60, -1.0, 0.5, 110}, {-18, -12, 90, 1.0, -0.5, 110}, {10, -20, -45, 2.5, -1.25, 100},
      {-10, 20, 15, -2.5, 1.25, 98}, {8, 8, 10, 14, 9.1, 125},       {-8, 8, -10, -14, -9.1, 125},
      {8, -8, 5, 14, -9.1, 125},     {-8, -8, -5, -14, 9.1, 125}};
  for (const auto& t : tilts) {
    ChessboardView v;
    v.rotation = viewRotation(t[0] * kDeg, t[1] * kDeg, t[2] * kDeg);
    v.translation = Eigen::Vector3d(t[3] * 1e-3, t[4] * 1e-3, t[5] * 1e-3);
    views.push_back(v);
  }
  return views;
}

}  // namespace ferro::testing
