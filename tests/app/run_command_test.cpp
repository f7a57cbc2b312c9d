// The exit-code policy of `ferro` (cli/run_command.hpp): bad input exits 2 with its message; a
// broken precondition inside a library is a bug, said as an internal error, never exit 2; any
// other fault exits 1.

#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cli/exit_codes.hpp"
#include "cli/run_command.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/control/reference.hpp"

namespace ferro::cli {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(RunCommandTest, AReturnedExitCodePassesThroughSilently) {
  std::ostringstream errors;
  EXPECT_EQ(runCommand([] { return 0; }, errors), kExitOk);
  EXPECT_EQ(runCommand([] { return kExitRuntimeFault; }, errors), kExitRuntimeFault);
  EXPECT_TRUE(errors.str().empty()) << errors.str();
}

TEST(RunCommandTest, BadInputExitsTwoWithItsMessage) {
  std::ostringstream errors;
  EXPECT_EQ(runCommand([]() -> int { throw ConfigError("s.yaml", "plant.seed", "expected a number"); }, errors),
            kExitBadInput);
  EXPECT_EQ(errors.str(), "ferro: s.yaml: key 'plant.seed': expected a number\n");
  errors.str("");
  EXPECT_EQ(runCommand([]() -> int { throw InputError("--out x: cannot create the folder"); }, errors), kExitBadInput);
  EXPECT_EQ(errors.str(), "ferro: --out x: cannot create the folder\n");
}

TEST(RunCommandTest, ABrokenPreconditionInsideALibraryIsAnInternalErrorNotBadInput) {
  std::ostringstream errors;
  // A real one: a line's ends must differ, which the scenario reader checks before it builds one.
  const int code = runCommand(
      [] {
        control::makeLine(Vec2::Zero(), Vec2::Zero(), 1e-3);
        return kExitOk;
      },
      errors);
  EXPECT_NE(code, kExitBadInput);
  EXPECT_EQ(code, kExitRuntimeFault);
  EXPECT_TRUE(contains(errors.str(), "ferro: internal error")) << errors.str();
  EXPECT_TRUE(contains(errors.str(), "makeLine: from and to must be distinct points")) << errors.str();
  errors.str("");
  EXPECT_EQ(runCommand([]() -> int { throw std::out_of_range("no coil 7"); }, errors), kExitRuntimeFault);
  EXPECT_TRUE(contains(errors.str(), "internal error")) << errors.str();
}

TEST(RunCommandTest, ARuntimeFaultExitsOneAndIsNotCalledABug) {
  std::ostringstream errors;
  EXPECT_EQ(runCommand([]() -> int { throw std::runtime_error("/dev/ttyUSB0: the DSP does not answer"); }, errors),
            kExitRuntimeFault);
  EXPECT_EQ(errors.str(), "ferro: /dev/ttyUSB0: the DSP does not answer\n");
}

}  // namespace
}  // namespace ferro::cli
