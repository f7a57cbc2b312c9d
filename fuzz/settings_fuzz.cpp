// Fuzz target: controller settings files, the Ipopt pass-through included
// (app/src/controller_settings.cpp, app/src/ipopt_options.cpp).

#include "ferro/app/controller_settings.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ferro::fuzz::parseOrRefuse(
      data, size, [](const std::string& text) { ferro::app::parseControllerSettings(text, "fuzz.yaml"); });
}
