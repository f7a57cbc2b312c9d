#pragma once
// A number option's check that refuses NaN and infinities: CLI11's own Range and
// NonNegativeNumber let "nan" through (every comparison with NaN is false).

#include <cmath>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace ferro::app::cli {

inline CLI::Validator finiteRange(double lo, double hi) {
  std::ostringstream what;
  what << "a finite number in [" << lo << ", " << hi << "]";
  const std::string expected = what.str();
  return CLI::Validator(
      [lo, hi, expected](std::string& text) -> std::string {
        double value = 0.0;
        const bool parsed = CLI::detail::lexical_cast(text, value);
        const bool ok = parsed && std::isfinite(value) && value >= lo && value <= hi;
        return ok ? std::string() : "expected " + expected + ", got '" + text.substr(0, 40) + "'";
      },
      "NUMBER");
}

}  // namespace ferro::app::cli
