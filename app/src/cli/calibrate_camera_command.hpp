#pragma once
// `ferro calibrate-camera IMAGES... --pattern ...`: the rig camera from pattern images (app/calibrate_camera.hpp).

#include "command_list.hpp"

namespace ferro::app::cli {

void addCalibrateCameraCommand(CLI::App& app, CommandList& commands);

}  // namespace ferro::app::cli
