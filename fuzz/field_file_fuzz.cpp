// Fuzz target: calibrated field maps, FIELD.yaml (model/src/field_file.cpp). A map that is
// accepted is also evaluated once inside its region, so that an accepted map is a usable one.

#include "ferro/model/field_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ferro::fuzz::parseOrRefuse(data, size, [](const std::string& text) {
    const ferro::CalibratedFieldMap map = ferro::parseFieldFile(text, "fuzz.yaml");
    ferro::FieldJet jet;
    const ferro::Vec2 inside = map.region().vertices().front();
    if (map.contains(inside)) map.evaluate(inside, 2, jet);
  });
}
