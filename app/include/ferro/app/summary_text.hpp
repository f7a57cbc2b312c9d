#pragma once
// The one-line account of a run that `ferro sim` and `ferro rig` print.

#include <string>

#include <nlohmann/json.hpp>

namespace ferro::app {

/// "NAME with CONTROLLER: droplet error rms ..., max ...; angle error rms ...; max |I| ...;
/// mean power ...[; coil N found dead at T s]", with n/a for metrics a run has none of.
std::string describeSummary(const nlohmann::json& summary);

}  // namespace ferro::app
