#include "ferro/app/calibrate_camera.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <opencv2/imgcodecs.hpp>

#include "ferro/app/input_bounds.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/app/json_report.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/rig_file.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

constexpr double kToDeg = 180.0 / M_PI;

cv::Mat readImage(const std::string& file) {
  std::error_code unreadable;  // a name too long or a loop of links: no image file either
  if (!std::filesystem::is_regular_file(file, unreadable)) throw InputError(file + ": no such image file");
  cv::Mat image;
  try {
    image = cv::imread(file, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) throw InputError(file + ": cannot read this as an image (PNG, JPEG, TIFF, BMP, ...)");
  if (static_cast<long>(image.cols) * image.rows > ferro::bounds::kMaxCameraPixels) {
    throw InputError(fmt::format("{}: is {}x{}, more than the {} pixels a rig camera's frame may have", file,
                                 image.cols, image.rows, ferro::bounds::kMaxCameraPixels));
  }
  if (image.depth() != CV_8U) {
    cv::Mat scaled;
    image.convertTo(scaled, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
    image = scaled;
  }
  return image;
}

}  // namespace

nlohmann::json calibrateCameraCommand(const CalibrateCameraOptions& options, std::ostream& out) {
  const estimation::CalibrationPattern pattern = estimation::parseCalibrationPattern(options.pattern);
  const Rig rig = loadRig(options.rig);
  if (options.images.size() + (options.plane.empty() ? 0 : 1) > bounds::kMaxRegistrationImages) {
    throw InputError(fmt::format("{} images: expected at most {} (10 to 20 views fix a lens)",
                                 options.images.size() + (options.plane.empty() ? 0 : 1),
                                 bounds::kMaxRegistrationImages));
  }
  std::vector<NamedPath> images;
  for (const std::string& file : options.images) images.push_back({"image", file});
  images.push_back({"--plane image", options.plane});
  requireOutputsApartFromInputs({{"--out", options.out}, {"--report", options.report}}, images);
  std::vector<estimation::CalibrationImage> views;
  for (const std::string& file : options.images) views.push_back({file, readImage(file)});
  std::size_t plane_view = 0;
  if (!options.plane.empty()) {
    const auto it = std::find(options.images.begin(), options.images.end(), options.plane);
    if (it != options.images.end()) {
      plane_view = static_cast<std::size_t>(it - options.images.begin());
    } else {
      views.push_back({options.plane, readImage(options.plane)});
      plane_view = views.size() - 1;
    }
  }
  const estimation::CameraCalibration result =
      estimation::calibrateCamera(views, plane_view, pattern, rig.camera, options.calibration);
  const CameraSettings& c = result.camera;
  const auto& k = c.lens.distortion;

  fmt::print(out, "the {}x{} {} was found in {} of {} images{}\n", pattern.columns, pattern.rows,
             pattern.kind == estimation::CalibrationPattern::Kind::kChessboard ? "chessboard" : "circle grid",
             result.used.size(), views.size(), result.rejected.empty() ? "" : "; not in:");
  for (const std::string& name : result.rejected) out << "  " << name << "\n";
  fmt::print(
      out,
      "lens: focal {:.2f} x {:.2f} px, principal point ({:.2f}, {:.2f}) px, distortion k1 {:.5f} k2 {:.5f} p1 {:.6f} "
      "p2 {:.6f} k3 {:.5f}; reprojection RMS {:.3f} px\n",
      c.lens.focal_px.x(), c.lens.focal_px.y(), c.lens.principal_px.x(), c.lens.principal_px.y(), k[0], k[1], k[2],
      k[3], k[4], result.reprojection_rms_px);
  fmt::print(
      out,
      "dish plane ({}): {:.6f} mm/px, rotation {:.4f} deg, centre ({:.3f}, {:.3f}) px; off the similarity RMS {:.3f} / "
      "max {:.3f} px; tilt {:.2f} deg\n",
      views[plane_view].name, c.mm_per_px, c.rotation_rad * kToDeg, c.centre_px.x(), c.centre_px.y(),
      result.plane_residual_rms_px, result.plane_residual_max_px, result.plane_tilt_rad * kToDeg);

  nlohmann::json report = {
      {"images", views.size()},
      {"used", result.used},
      {"rejected", result.rejected},
      {"width_px", c.width_px},
      {"height_px", c.height_px},
      {"focal_px", {c.lens.focal_px.x(), c.lens.focal_px.y()}},
      {"principal_px", {c.lens.principal_px.x(), c.lens.principal_px.y()}},
      {"distortion", {k[0], k[1], k[2], k[3], k[4]}},
      {"reprojection_rms_px", result.reprojection_rms_px},
      {"plane_image", views[plane_view].name},
      {"mm_per_px", c.mm_per_px},
      {"rotation_deg", c.rotation_rad * kToDeg},
      {"centre_px", {c.centre_px.x(), c.centre_px.y()}},
      {"plane_residual_rms_px", result.plane_residual_rms_px},
      {"plane_residual_max_px", result.plane_residual_max_px},
      {"plane_tilt_deg", result.plane_tilt_rad * kToDeg},
  };
  Rig registered = rig;
  registered.camera = c;
  const std::string summary = fmt::format("reprojection RMS {:.3f} px over {} views; plane view {}, tilt {:.2f} deg",
                                          result.reprojection_rms_px, result.used.size(), views[plane_view].name,
                                          result.plane_tilt_rad * kToDeg);
  saveRigFile(
      options.out, registered,
      {"Camera registered by `ferro calibrate-camera` (pattern " + options.pattern + ") on rig " + options.rig + ":",
       summary});
  out << "wrote " << options.out << "\n";
  if (!options.report.empty()) {
    writeJsonReport(options.report, report);
    out << "wrote " << options.report << "\n";
  }
  return report;
}

}  // namespace ferro::app
