#include "cli/options.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "ferro/app/input_bounds.hpp"

namespace ferro::cli {
namespace {

/// How a refused value is quoted: its first 40 characters.
std::string excerpt(const std::string& text) { return text.substr(0, 40); }

}  // namespace

CLI::Validator finiteIn(double lo, double hi, bool lo_open, const std::string& what) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0.0;
        const bool parsed = CLI::detail::lexical_cast(text, value);
        const bool ok = parsed && std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
        return ok ? std::string() : fmt::format("expected {}, got '{}'", what, excerpt(text));
      },
      "NUMBER");
}

CLI::Validator positive() { return finiteIn(0.0, std::numeric_limits<double>::max(), true, "a finite number > 0"); }

CLI::Validator nonNegative() {
  return finiteIn(0.0, std::numeric_limits<double>::max(), false, "a finite number >= 0");
}

CLI::Validator finiteRange(double lo, double hi) {
  return finiteIn(lo, hi, false, fmt::format("a number in [{:g}, {:g}]", lo, hi));
}

CLI::Validator seedCheck() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string digits = fmt::to_string(app::bounds::kMaxSeed);
        const bool all_digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        const std::string trimmed =
            all_digits ? text.substr(std::min(text.find_first_not_of('0'), text.size() - 1)) : "";
        const bool in_range =
            all_digits && (trimmed.size() < digits.size() || (trimmed.size() == digits.size() && trimmed <= digits));
        return in_range ? std::string()
                        : fmt::format("expected a whole number from 0 to {}, got '{}'", digits, excerpt(text));
      },
      "SEED");
}

CLI::Option* addScaledOption(CLI::App* command, const std::string& name, double& si, double to_si,
                             const std::string& help) {
  return command
      ->add_option_function<double>(
          name, [&si, to_si](double v) { si = v * to_si; }, help)
      ->default_str(fmt::format("{:g}", si / to_si));
}

CLI::Option* addBudgetOption(CLI::App* command, mpc::BudgetMode& mode) {
  return command
      ->add_option_function<std::string>(
          "--budget",
          [&mode](const std::string& name) {
            mode = name == "wall" ? mpc::BudgetMode::kWall : mpc::BudgetMode::kVirtual;
          },
          "How the NMPC's solve budget is counted: virtual (the modelled cost of the solver's work: the "
          "same run on a quiet or a busy machine) or wall (the wall clock, as on the rig: results depend "
          "on the machine's load)")
      ->check(CLI::IsMember({"virtual", "wall"}))
      ->default_str("virtual");
}

CLI::Option* addProfileOption(CLI::App* command, std::optional<app::PlantProfile>& profile, const std::string& help) {
  return command
      ->add_option_function<std::string>(
          "--profile", [&profile](const std::string& name) { profile = app::plantProfileFromName(name); }, help)
      ->check(CLI::IsMember(app::plantProfileNames()));
}

}  // namespace ferro::cli
