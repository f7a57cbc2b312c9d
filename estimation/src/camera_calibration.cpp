#include "ferro/estimation/camera_calibration.hpp"

#include <cfloat>
#include <cmath>
#include <complex>
#include <regex>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "ferro/model/input_error.hpp"

namespace ferro::estimation {
namespace {

using Complex = std::complex<double>;

/// Patterns smaller than this cannot fix a similarity and four distortion terms, larger ones
/// do not fit any camera.
constexpr int kMinPatternPoints = 2;
constexpr int kMaxPatternPoints = 200;
constexpr double kMaxPitchMm = 1000.0;
/// cv::calibrateCamera's Levenberg-Marquardt: stop at machine precision or after this many steps.
constexpr int kCalibrationIterations = 200;

/// The flip between image rows (down) and world y (up).
Vec2 flip(const Vec2& v) { return Vec2(v.x(), -v.y()); }

bool findPattern(const cv::Mat& image, const CalibrationPattern& pattern, std::vector<cv::Point2f>& points) {
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else {
    cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  }
  const cv::Size size(pattern.columns, pattern.rows);
  if (pattern.kind == CalibrationPattern::Kind::kChessboard) {
    // The sector-based detector finds the corners to sub-pixel accuracy on its own and copes
    // with blur and uneven light better than the classic one with cornerSubPix.
    return cv::findChessboardCornersSB(grey, size, points,
                                       cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
  }
  return cv::findCirclesGrid(grey, size, points, cv::CALIB_CB_SYMMETRIC_GRID);
}

/// The pattern's points in its own plane, row by row as the detectors order them, centred on
/// the pattern's middle [m].
std::vector<cv::Point3f> patternPoints(const CalibrationPattern& p) {
  std::vector<cv::Point3f> points;
  for (int j = 0; j < p.rows; ++j) {
    for (int i = 0; i < p.columns; ++i) {
      points.emplace_back(static_cast<float>((i - 0.5 * (p.columns - 1)) * p.pitch_m),
                          static_cast<float>((j - 0.5 * (p.rows - 1)) * p.pitch_m), 0.0f);
    }
  }
  return points;
}

/// The plane's pose as the camera model's similarity, fitted to the plane view's ideal pixels.
/// The pattern's grid looks the same after a half turn (a quarter turn when it is square) and
/// after mirroring, so which detected point is which corner is open: the reading taken is the
/// one that makes the map a proper similarity (rows along world x, columns along -y as the
/// detector orders them) with the rotation nearest zero.
void fitPlane(const std::vector<Vec2>& ideal_px, const std::vector<cv::Point3f>& board, bool square,
              CameraCalibration& out) {
  const std::size_t n = ideal_px.size();
  Vec2 centre = Vec2::Zero();
  for (const Vec2& u : ideal_px) centre += u;
  centre /= static_cast<double>(n);

  // Does the detector's order mirror the world? Fit the linear part of the map on the flipped
  // image points; a negative determinant is a mirror image.
  Eigen::Matrix2d bb = Eigen::Matrix2d::Zero(), ub = Eigen::Matrix2d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 b(board[k].x, board[k].y);
    bb += b * b.transpose();
    ub += flip(ideal_px[k] - centre) * b.transpose();
  }
  const double mirror = (ub * bb.inverse()).determinant() < 0.0 ? -1.0 : 1.0;
  std::vector<Complex> world(n);
  Complex numerator = 0.0;
  double denominator = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    world[k] = Complex(board[k].x, mirror * board[k].y);
    const Vec2 z = flip(ideal_px[k] - centre);
    numerator += Complex(z.x(), z.y()) * std::conj(world[k]);
    denominator += std::norm(world[k]);
  }
  // flip(u - centre) = a w with a = e^{i rotation} / (m per px): least squares over the points.
  // Turning the board by a symmetry of its grid turns a by as much, so the rotation is taken
  // modulo that symmetry, nearest zero.
  const Complex a = numerator / denominator;
  const double rotation = std::remainder(std::arg(a), square ? M_PI / 2.0 : M_PI);

  double sum_squares = 0.0;
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 z = flip(ideal_px[k] - centre);
    const double residual = std::abs(Complex(z.x(), z.y()) - a * world[k]);
    sum_squares += residual * residual;
    worst = std::max(worst, residual);
  }
  out.camera.centre_px = centre;
  out.camera.rotation_rad = rotation;
  out.camera.mm_per_px = 1e3 / std::abs(a);
  out.plane_residual_rms_px = std::sqrt(sum_squares / static_cast<double>(n));
  out.plane_residual_max_px = worst;
}

}  // namespace

CalibrationPattern parseCalibrationPattern(const std::string& text) {
  static const std::regex kForm(R"((chessboard|circles):(\d{1,4})x(\d{1,4}):([0-9]*\.?[0-9]+))");
  std::smatch m;
  const std::string expected =
      "expected chessboard:COLSxROWS:SQUARE_MM or circles:COLSxROWS:SPACING_MM (inner corners or circles per row "
      "and per column, e.g. chessboard:9x6:5), got '" +
      text.substr(0, 60) + "'";
  if (!std::regex_match(text, m, kForm)) throw InputError(expected);
  CalibrationPattern p;
  p.kind = m[1] == "chessboard" ? CalibrationPattern::Kind::kChessboard : CalibrationPattern::Kind::kCircleGrid;
  p.columns = std::stoi(m[2]);
  p.rows = std::stoi(m[3]);
  const double pitch_mm = std::stod(m[4]);
  if (p.columns < kMinPatternPoints || p.rows < kMinPatternPoints || p.columns > kMaxPatternPoints ||
      p.rows > kMaxPatternPoints) {
    throw InputError(fmt::format("{}: each count must lie in {}..{}", expected, kMinPatternPoints, kMaxPatternPoints));
  }
  if (!(pitch_mm > 0.0 && pitch_mm <= kMaxPitchMm)) {
    throw InputError(
        fmt::format("{}: the square size must lie in (0, {}] mm", expected, static_cast<int>(kMaxPitchMm)));
  }
  p.pitch_m = pitch_mm * 1e-3;
  return p;
}

CameraCalibration calibrateCamera(const std::vector<CalibrationImage>& images, std::size_t plane_view,
                                  const CalibrationPattern& pattern, const CameraSettings& base,
                                  const CameraCalibrationSettings& settings) {
  if (images.empty() || plane_view >= images.size()) throw std::invalid_argument("calibrateCamera: no plane view");
  const cv::Size size = images.front().image.size();
  CameraCalibration out;
  out.camera = base;
  out.camera.width_px = size.width;
  out.camera.height_px = size.height;

  const std::vector<cv::Point3f> board = patternPoints(pattern);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::size_t plane_index = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const CalibrationImage& view = images[i];
    if (view.image.empty() || view.image.depth() != CV_8U) {
      throw InputError(view.name + ": expected an 8-bit grey or colour image");
    }
    if (view.image.size() != size) {
      throw InputError(fmt::format("{}: is {}x{}, the first image {} {}x{}; expected every view from the one camera",
                                   view.name, view.image.cols, view.image.rows, images.front().name, size.width,
                                   size.height));
    }
    std::vector<cv::Point2f> points;
    if (!findPattern(view.image, pattern, points)) {
      if (i == plane_view) {
        throw InputError(
            fmt::format("{}: the plane view shows no {}x{} pattern; expected the pattern flat on the dish "
                        "floor, whole and in focus",
                        view.name, pattern.columns, pattern.rows));
      }
      out.rejected.push_back(view.name);
      continue;
    }
    if (i == plane_view) plane_index = object_points.size();
    object_points.push_back(board);
    image_points.push_back(std::move(points));
    out.used.push_back(view.name);
  }
  if (static_cast<int>(object_points.size()) < settings.min_views) {
    throw InputError(
        fmt::format("the pattern was found in {} of {} images; expected at least {} views (tilted in "
                    "different directions) to fit the lens",
                    object_points.size(), images.size(), settings.min_views));
  }

  cv::Mat camera_matrix, distortion;
  std::vector<cv::Mat> rotations, translations;
  const int flags = settings.fit_k3 ? 0 : cv::CALIB_FIX_K3;
  out.reprojection_rms_px = cv::calibrateCamera(
      object_points, image_points, size, camera_matrix, distortion, rotations, translations, flags,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, kCalibrationIterations, DBL_EPSILON));
  LensSettings& lens = out.camera.lens;
  lens.focal_px = Vec2(camera_matrix.at<double>(0, 0), camera_matrix.at<double>(1, 1));
  lens.principal_px = Vec2(camera_matrix.at<double>(0, 2), camera_matrix.at<double>(1, 2));
  for (std::size_t k = 0; k < lens.distortion.size(); ++k)
    lens.distortion[k] = distortion.at<double>(static_cast<int>(k));

  std::vector<Vec2> ideal;
  for (const cv::Point2f& p : image_points[plane_index]) {
    Vec2 u;
    if (!undistortPixel(lens, Vec2(p.x, p.y), u)) {
      throw InputError(images[plane_view].name +
                       ": the fitted lens cannot be undone at the plane view's points; "
                       "expected views that cover the image");
    }
    ideal.push_back(u);
  }
  fitPlane(ideal, board, pattern.columns == pattern.rows, out);
  cv::Mat rotation;
  cv::Rodrigues(rotations[plane_index], rotation);
  out.plane_tilt_rad = std::acos(std::min(1.0, std::abs(rotation.at<double>(2, 2))));
  return out;
}

}  // namespace ferro::estimation
