// Fuzz target: rig files (model/src/rig.cpp).

#include "ferro/model/rig.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ferro::fuzz::parseOrRefuse(data, size, [](const std::string& text) { ferro::parseRig(text, "fuzz.yaml"); });
}
