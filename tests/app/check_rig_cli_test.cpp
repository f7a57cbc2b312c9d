// `ferro check-rig` end to end: on the simulated rig of a scenario whose plant has two coils'
// cables swapped and one coil reversed (found, named, exit 1) or none (exit 0), and on the real
// rig's path against `ferro dsp-emulator` and a recording (the pulses reach the DSP as planned;
// a check cut short by the recording's end exits 1 with the coils commanded to zero).

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/emulator_process.hpp"
#include "app/test_support.hpp"

namespace ferro::app {
namespace {

using testing::contains;

using testing::commandRows;
using testing::Emulator;
using testing::runFerro;

std::string scenario(const std::filesystem::path& dir, const std::string& plant) {
  return testing::writeFile(dir / "s.yaml", R"(name: check
duration_s: 1
task: {kind: track, path: {kind: circle, center_mm: [0, 0], diameter_mm: 10, omega_rad_s: 0.2}}
initial: {droplet_mm: [0, 0]}
plant: {seed: 5)" + plant + "}\n");
}

TEST(CheckRigCliTest, SwappedAndReversedCoilsOnTheSimulatedRigAreNamedWithWhatToFix) {
  const auto dir = testing::freshDir("check_rig_wrong");
  const auto r = runFerro("check-rig --sim " + scenario(dir, ", swapped_coils: [[2, 3]], inverted_coils: [4]"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "channel 2: moved the droplet")) << r.output;
  EXPECT_TRUE(contains(r.output, "towards coil 3 (144 deg)")) << r.output;
  EXPECT_TRUE(contains(r.output, "channels 2 and 3 drive each other's coils: swap their cables")) << r.output;
  EXPECT_TRUE(contains(r.output, "the coil on channel 4 (coil 4 (216 deg)) is wired the other way round")) << r.output;
  EXPECT_TRUE(contains(r.output, "check failed")) << r.output;
}

TEST(CheckRigCliTest, ARigAsItsFileSaysPasses) {
  const auto dir = testing::freshDir("check_rig_right");
  const auto r = runFerro("check-rig --sim " + scenario(dir, ""));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "check passed")) << r.output;
  // A shipped scenario's droplet starts 13.2 mm off the centre, on the paper profile's floor that
  // pins it: far from a coil at 1.5 A it does not let go (the report says so), at the rig's
  // limit it does. The pulses are ramped and end once the droplet has moved, whatever the current.
  const std::string shipped = std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-none.yaml";
  const auto weak = runFerro("check-rig --sim " + shipped);
  EXPECT_EQ(weak.exit_code, 1) << weak.output;
  EXPECT_TRUE(contains(weak.output, "did not move the droplet enough to tell")) << weak.output;
  EXPECT_TRUE(contains(weak.output, "the current high enough?")) << weak.output;
  const auto strong = runFerro("check-rig --sim " + shipped + " --current-a 2.5");
  EXPECT_EQ(strong.exit_code, 0) << strong.output;
  EXPECT_TRUE(contains(strong.output, "check passed")) << strong.output;
}

TEST(CheckRigCliTest, OnTheRealRigsPathThePulsesReachTheDspAndTheCoilsEndAtZero) {
  const auto dir = testing::freshDir("check_rig_emulator");
  const std::string s = scenario(dir, "");
  const std::string video = (dir / "frames.avi").string();
  ASSERT_EQ(runFerro("sim " + s + " --controller pid --out " + (dir / "sim").string() + " --video " + video).exit_code,
            0);
  const std::string log = (dir / "commands.csv").string();
  Emulator emulator({"--log", log});
  // The recording lasts 1 s: the rest, then the first pulse; then the camera ends.
  const auto r = runFerro("check-rig --port " + emulator.path() + " --camera " + video +
                          " --reply-timeout-ms 50 --watchdog-ms 1000 --max-frame-age-ms 5000");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "camera_ended")) << r.output;
  EXPECT_TRUE(contains(r.output, "did not run to its end")) << r.output;
  EXPECT_TRUE(contains(r.output, "check failed")) << r.output;
  emulator.stop();
  const auto rows = commandRows(log);
  ASSERT_GE(rows.size(), 3u);
  // The greeting, the rest (cycle 0 is in it), then single pulses (channel 1's, and channel 2's
  // if the machine is so slow that the recording lasts into it), at most 1.5 A.
  EXPECT_EQ(rows[1][3], "0");
  int pulse = 0;
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
    int on = 0;
    for (std::size_t c = 3; c < 8; ++c) {
      const int ma = std::stoi(rows[i][c]);
      EXPECT_TRUE(ma >= 0 && ma <= 1500) << "row " << i << " coil " << c - 2;
      on += ma != 0 ? 1 : 0;
    }
    EXPECT_LE(on, 1) << "row " << i;
    pulse += rows[i][3] != "0" ? 1 : 0;
  }
  EXPECT_GT(pulse, 0) << "channel 1's pulse";
  EXPECT_EQ(rows.back()[2], "0");
  for (std::size_t i = 3; i < 8; ++i) EXPECT_EQ(rows.back()[i], "0");
}

TEST(CheckRigCliTest, BadArgumentsExitTwoBeforeAnythingIsSent) {
  const auto dir = testing::freshDir("check_rig_bad");
  const std::string s = scenario(dir, "");
  const std::vector<std::string> cases = {"",
                                          "--port /dev/null",
                                          "--sim " + s + " --port /dev/null",
                                          "--sim " + s + " --current-a 2.6",
                                          "--sim " + s + " --pulse-s nan",
                                          "--sim /nonexistent.yaml",
                                          "--camera x.avi --port /dev/null --current-a 3",
                                          "--port /dev/null --camera x.avi --seed 3"};
  for (const std::string& args : cases) {
    const auto r = runFerro("check-rig " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  }
  const auto beyond = runFerro("check-rig --sim " + s + " --current-a 2.6");
  EXPECT_TRUE(contains(beyond.output, "the rig's limit")) << beyond.output;
}

}  // namespace
}  // namespace ferro::app
