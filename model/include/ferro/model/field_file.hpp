#pragma once
// FIELD.yaml: a calibrated field map on disk (docs/calibration.md). Read strictly like every
// Ferro file: a missing, misspelt or out-of-range key is a ConfigError naming file and key.

#include <string>
#include <vector>

#include "ferro/model/calibrated_field_map.hpp"

namespace ferro {

/// Throws ConfigError for a file that cannot be read or does not describe a valid map.
CalibratedFieldMap loadFieldFile(const std::string& file);
/// The same from YAML text; `label` names it in messages.
CalibratedFieldMap parseFieldFile(const std::string& yaml_text, const std::string& label);
/// Writes the map, with `comment` lines (without '#') at the top. Throws ConfigError when the
/// file cannot be written.
void saveFieldFile(const std::string& file, const CalibratedFieldMap& map,
                   const std::vector<std::string>& comment = {});

}  // namespace ferro
