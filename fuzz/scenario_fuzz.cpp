// Fuzz target: scenario files (app/src/scenario.cpp on model/src/yaml_section.cpp).

#include "ferro/app/scenario.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ferro::fuzz::parseOrRefuse(data, size,
                                    [](const std::string& text) { ferro::app::parseScenario(text, "fuzz.yaml"); });
}
