#pragma once
// The field map the controllers plan on, as the rig's `field_map` key names it: the analytic
// monopole map of the rig's coil settings, or a calibrated map from its FIELD.yaml.

#include <memory>

#include "ferro/model/field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro {

/// Throws ConfigError when a calibrated map's file cannot be read.
std::unique_ptr<FieldMap> makeControllerFieldMap(const Rig& rig);

}  // namespace ferro
