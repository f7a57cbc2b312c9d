// The option helpers the sub-commands share (cli/options.hpp): an option in edge units lands in
// SI and shows its default in the edge unit; finite-number and seed checks refuse what CLI11
// alone would let through.

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/options.hpp"

namespace ferro::cli {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// Parses `args` (without the program name) into `app`; returns CLI11's refusal, empty when none.
std::string parse(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(CliOptionsTest, AScaledOptionIsReadInItsUnitAndStoredInSi) {
  CLI::App app;
  double timeout_s = 0.006;
  addScaledOption(&app, "--timeout-ms", timeout_s, 1e-3, "How long")->check(positive());
  EXPECT_TRUE(contains(app.help(), "--timeout-ms FLOAT:NUMBER=6")) << app.help();
  EXPECT_EQ(parse(app, {"--timeout-ms", "12.5"}), "");
  EXPECT_DOUBLE_EQ(timeout_s, 0.0125);
}

TEST(CliOptionsTest, FiniteChecksRefuseNanInfinityAndTheWrongSide) {
  for (const char* bad : {"nan", "inf", "-1", "0", "many"}) {
    CLI::App app;
    double value = 1.0;
    app.add_option("--x", value)->check(positive());
    EXPECT_TRUE(contains(parse(app, {"--x", bad}), "expected a finite number > 0")) << bad;
  }
  CLI::App app;
  double fraction = 0.0;
  app.add_option("--p", fraction)->check(finiteRange(0.0, 1.0));
  EXPECT_TRUE(contains(parse(app, {"--p", "1.5"}), "expected a number in [0, 1], got '1.5'"));
  EXPECT_EQ(parse(app, {"--p", "0.25"}), "");
  EXPECT_DOUBLE_EQ(fraction, 0.25);
}

TEST(CliOptionsTest, ASeedIsDigitsUpToTheLargestSeed) {
  for (const char* bad : {"-1", "2147483648", "18446744073709551616", "1e3", ""}) {
    CLI::App app;
    std::uint64_t seed = 1;
    addSeedOption(&app, "--seed", seed, "Seed");
    EXPECT_TRUE(contains(parse(app, {"--seed", bad}), "expected a whole number from 0 to 2147483647")) << bad;
  }
  CLI::App app;
  std::optional<std::uint64_t> seed;
  addSeedOption(&app, "--seed", seed, "Seed");
  EXPECT_EQ(parse(app, {"--seed", "0002147483647"}), "");
  EXPECT_EQ(seed, std::optional<std::uint64_t>(2147483647));
}

TEST(CliOptionsTest, TheBudgetIsVirtualOrWall) {
  CLI::App app;
  mpc::BudgetMode mode = mpc::BudgetMode::kVirtual;
  addBudgetOption(&app, mode);
  EXPECT_EQ(parse(app, {"--budget", "wall"}), "");
  EXPECT_EQ(mode, mpc::BudgetMode::kWall);
  CLI::App other;
  addBudgetOption(&other, mode);
  EXPECT_TRUE(contains(parse(other, {"--budget", "fast"}), "fast not in {virtual,wall}"));
}

}  // namespace
}  // namespace ferro::cli
