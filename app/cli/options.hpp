#pragma once
// The option helpers the sub-commands share: checks for finite numbers, seeds, options given
// in edge units (mm, ms, mT) and stored in SI, and --budget.

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "ferro/app/plant_profile.hpp"
#include "ferro/mpc/nmpc_settings.hpp"

namespace ferro::cli {

/// A number within [lo, hi] (or (lo, hi] when lo_open) that is finite: CLI11's own
/// PositiveNumber and Range let "nan" through (every comparison with NaN is false), and inf
/// through the open ends. `what` is the refusal's "expected ...".
CLI::Validator finiteIn(double lo, double hi, bool lo_open, const std::string& what);
/// A finite number > 0.
CLI::Validator positive();
/// A finite number >= 0.
CLI::Validator nonNegative();
/// A finite number in [lo, hi].
CLI::Validator finiteRange(double lo, double hi);

/// A seed: decimal digits only, at most bounds::kMaxSeed. CLI11 alone would read "-1" and
/// values past 2^64 as the largest unsigned number.
CLI::Validator seedCheck();

/// Adds `name` as a seed stored in `seed` (std::uint64_t or std::optional<std::uint64_t>).
template <typename Seed>
CLI::Option* addSeedOption(CLI::App* command, const std::string& name, Seed& seed, const std::string& help) {
  return command
      ->add_option_function<std::string>(
          name, [&seed](const std::string& text) { seed = std::stoull(text); }, help)
      ->check(seedCheck());
}

/// An option given in edge units (mm, ms, mT) and stored in SI: value * to_si. Help shows the
/// default in the edge unit.
CLI::Option* addScaledOption(CLI::App* command, const std::string& name, double& si, double to_si,
                             const std::string& help);

/// --budget virtual|wall (ferro sim, ferro study).
CLI::Option* addBudgetOption(CLI::App* command, mpc::BudgetMode& mode);

/// --profile ideal|paper (ferro sim, ferro study): the simulated rig's plant profile
/// (docs/plant.md), replacing the scenario's plant.profile.
CLI::Option* addProfileOption(CLI::App* command, std::optional<app::PlantProfile>& profile, const std::string& help);

}  // namespace ferro::cli
