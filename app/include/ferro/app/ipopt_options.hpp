#pragma once
// The `nmpc.ipopt:` pass-through of a settings file, checked against Ipopt's own register of
// options (names, types, ranges and valid strings of this Ipopt build) when the file is read:
// Ipopt itself only prints a warning to stdout for an option it does not know and goes on.

#include <string>
#include <utility>
#include <vector>

#include "ferro/model/yaml_section.hpp"

namespace ferro::app {

/// The section's options as (name, value) text, in file order, each value written so that the
/// NMPC's setter passes it as the option's type. Throws ConfigError naming the file and the
/// key for an unknown option (with the nearest known name), a value of the wrong type or out of
/// range, and options that the settings set themselves (naming the settings key to use).
std::vector<std::pair<std::string, std::string>> readIpoptOptions(YamlSection& section);

}  // namespace ferro::app
