// Fuzz target: field-measurement CSV files (app/src/measurement_csv.cpp).

#include "ferro/app/measurement_csv.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ferro::fuzz::parseOrRefuse(data, size,
                                    [](const std::string& text) { ferro::app::parseMeasurements(text, "fuzz.csv"); });
}
