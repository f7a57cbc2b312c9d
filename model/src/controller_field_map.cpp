#include "ferro/model/controller_field_map.hpp"

#include "ferro/model/field_file.hpp"
#include "ferro/model/monopole_field_map.hpp"

namespace ferro {

std::unique_ptr<FieldMap> makeControllerFieldMap(const Rig& rig) {
  if (rig.field_map.kind == FieldMapSettings::Kind::kCalibrated) {
    return std::make_unique<CalibratedFieldMap>(loadFieldFile(rig.field_map.file));
  }
  return std::make_unique<MonopoleFieldMap>(MonopoleFieldMap::fromRig(rig));
}

}  // namespace ferro
