// Fuzz target: run logs as `ferro identify` reads them (app/src/motion_log.cpp).

#include "ferro/app/motion_log.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ferro::fuzz::parseOrRefuse(data, size,
                                    [](const std::string& text) { ferro::app::parseMotionLog(text, "fuzz.csv"); });
}
