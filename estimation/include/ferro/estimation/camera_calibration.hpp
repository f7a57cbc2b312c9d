#pragma once
// Camera registration (docs/calibration.md, "Camera registration"): from images of a printed
// pattern, the lens (cv::calibrateCamera over every view) and the pose of the dish plane (one
// view of the pattern lying on the dish floor, its centre on the workspace centre, its rows
// along the world's x axis, i.e. towards coil 1) as the rig camera's scale, rotation and centre.
//
// The plane's pose is a similarity: the camera looks straight down at the dish. A tilted camera
// shows as a residual of that fit and as the view's tilt, both reported.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ferro/model/rig.hpp"

namespace ferro::estimation {

struct CalibrationPattern {
  enum class Kind { kChessboard, kCircleGrid };
  Kind kind = Kind::kChessboard;
  /// Inner corners (chessboard) or circles (grid) along a row and along a column.
  int columns = 9;
  int rows = 6;
  /// Side of a square, or the distance between neighbouring circle centres [m].
  double pitch_m = 0.0;
};

/// Parses `chessboard:COLSxROWS:SQUARE_MM` or `circles:COLSxROWS:SPACING_MM`. Throws
/// std::invalid_argument with what was expected.
CalibrationPattern parseCalibrationPattern(const std::string& text);

struct CameraCalibrationSettings {
  /// Also fit the sixth-order radial term k3 (wide lenses); otherwise k3 = 0, which keeps a
  /// fit over few views from bending the periphery where it has no points.
  bool fit_k3 = false;
  /// Views the pattern must be found in, the plane's view among them: fewer cannot pin down
  /// a focal length, a principal point and four distortion terms.
  int min_views = 3;
};

/// One image and the name messages call it by.
struct CalibrationImage {
  std::string name;
  cv::Mat image;
};

struct CameraCalibration {
  /// The registered camera: the input's fps, the images' size, the lens, and the plane's pose.
  CameraSettings camera;
  /// cv::calibrateCamera's RMS reprojection error over every view used [px].
  double reprojection_rms_px = 0.0;
  /// How far the plane view's undistorted points lie from the fitted similarity, RMS and max
  /// [px]: detection noise, plus the perspective of a tilted camera.
  double plane_residual_rms_px = 0.0;
  double plane_residual_max_px = 0.0;
  /// Angle between the plane view's pattern normal and the optical axis [rad].
  double plane_tilt_rad = 0.0;
  /// The views the pattern was found in, and those it was not (by name).
  std::vector<std::string> used;
  std::vector<std::string> rejected;
};

/// Registers the camera from `images` (8-bit grey or BGR, all of one size); `plane_view`
/// indexes the view of the pattern on the dish floor. `base` gives what images cannot (fps).
/// Throws std::invalid_argument when the images differ in size, the plane view shows no
/// pattern, or too few views do.
CameraCalibration calibrateCamera(const std::vector<CalibrationImage>& images, std::size_t plane_view,
                                  const CalibrationPattern& pattern, const CameraSettings& base,
                                  const CameraCalibrationSettings& settings = CameraCalibrationSettings{});

}  // namespace ferro::estimation
