#pragma once
// `ferro calibrate-camera IMAGES... --pattern chessboard:COLSxROWS:SQUARE_MM --out RIG.yaml`:
// registers the rig camera from pattern images (estimation/camera_calibration.hpp) and writes
// the rig file with its camera section: image size, lens, and the dish plane's scale, rotation
// and centre (docs/calibration.md "Camera registration").

#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ferro/estimation/camera_calibration.hpp"

namespace ferro::app {

struct CalibrateCameraOptions {
  std::vector<std::string> images;
  std::string pattern;
  /// The view of the pattern lying on the dish floor; empty: the first image.
  std::string plane;
  /// The rig the camera section goes into (its other sections are kept).
  std::string rig = "paper";
  std::string out;
  std::string report;
  estimation::CameraCalibrationSettings calibration;
};

/// Registers the camera, prints the result to `out`, writes the rig file (and the report);
/// returns the report. Throws ConfigError / std::invalid_argument for unreadable images, a bad
/// pattern, a plane view without the pattern or too few views, before anything is written.
nlohmann::json calibrateCameraCommand(const CalibrateCameraOptions& options, std::ostream& out);

}  // namespace ferro::app
