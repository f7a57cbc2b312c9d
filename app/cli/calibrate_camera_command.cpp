// ferro calibrate-camera IMAGES... --pattern chessboard:COLSxROWS:SQUARE_MM --out RIG.yaml: the rig
// camera from pattern images (docs/calibration.md, "Camera registration").

#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "ferro/app/calibrate_camera.hpp"

namespace ferro::cli {

Command addCalibrateCameraCommand(CLI::App& app) {
  auto options = std::make_shared<app::CalibrateCameraOptions>();
  CLI::App* command = app.add_subcommand(
      "calibrate-camera",
      "Register the rig camera from images of a printed pattern: the lens (all views, tilted in different directions) and "
      "the dish plane's scale, rotation and centre (one view lying on the dish floor, centred, rows towards coil 1); "
      "writes a rig file with that camera section");
  command->add_option("images", options->images, "Images of the pattern (PNG, JPEG, ...), all from the rig camera")
      ->required();
  command
      ->add_option("--pattern", options->pattern,
                   "chessboard:COLSxROWS:SQUARE_MM (inner corners per row and column) or circles:COLSxROWS:SPACING_MM")
      ->required();
  command->add_option("--out", options->out, "The rig file to write")->required();
  command->add_option("--rig", options->rig, "The rig whose other sections the output keeps")->capture_default_str();
  command->add_option(
      "--plane", options->plane,
      "The view of the pattern lying flat on the dish floor, its centre on the workspace centre, its rows "
      "along the world x axis (default: the first image)");
  command->add_flag("--fit-k3", options->calibration.fit_k3,
                    "Also fit the sixth-order radial term k3 (wide-angle lenses)");
  command->add_option("--report", options->report, "Write the registration as JSON");
  return {command, [options] {
            app::calibrateCameraCommand(*options, std::cout);
            return kExitOk;
          }};
}

}  // namespace ferro::cli
