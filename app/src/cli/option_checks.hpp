#pragma once
// Checks of option values shared by the sub-commands' registration functions.

#include <cmath>
#include <string>

#include <CLI/CLI.hpp>

namespace ferro::app::cli {

/// A finite number within [lo, hi]: CLI11's own Range lets "nan" through (every comparison with
/// NaN is false). `what` says what was expected.
inline CLI::Validator finiteWithin(double lo, double hi, const std::string& what) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0.0;
        const bool ok = CLI::detail::lexical_cast(text, value) && std::isfinite(value) && value >= lo && value <= hi;
        return ok ? std::string() : "expected " + what + ", got '" + text.substr(0, 40) + "'";
      },
      "NUMBER");
}

}  // namespace ferro::app::cli
