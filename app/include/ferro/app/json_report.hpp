#pragma once
// The `--report R.json` of the commands that fit something (calibrate, calibrate-camera,
// identify): the fit's numbers as one indented JSON document.

#include <string>

#include <nlohmann/json.hpp>

namespace ferro::app {

/// Writes `report` to `file`; throws ConfigError naming the file when it cannot be written
/// (its folder was checked writable when the command read its arguments).
void writeJsonReport(const std::string& file, const nlohmann::json& report);

}  // namespace ferro::app
