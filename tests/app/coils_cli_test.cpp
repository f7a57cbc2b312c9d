// `ferro coils` against `ferro dsp-emulator` (the reference firmware on a pseudo-terminal): set,
// pulse, ramp and sequence arrive as the emulator's log shows, the DSP's measured currents are
// printed, currents beyond the rig's limit are refused before anything is sent, and every exit
// — the end, SIGINT, a DSP fault — leaves the coils commanded to zero with the coils disabled.

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "app/child_process.hpp"
#include "app/emulator_process.hpp"
#include "app/test_support.hpp"

namespace ferro::app {
namespace {

using testing::contains;

using testing::ChildProcess;
using testing::commandRows;
using testing::Emulator;
using testing::runFerro;

/// The emulator's rows as (enable, five currents in mA).
struct Command {
  bool enable;
  std::vector<int> ma;
};
std::vector<Command> commands(const std::filesystem::path& log) {
  std::vector<Command> out;
  for (const auto& row : commandRows(log.string())) {
    Command c{row.at(2) == "1", {}};
    for (std::size_t i = 3; i < 8; ++i) c.ma.push_back(std::stoi(row.at(i)));
    out.push_back(c);
  }
  return out;
}

std::string stop(Emulator& emulator) { return emulator.stop(); }

void expectEndsDisabledAtZero(const std::vector<Command>& sent) {
  ASSERT_FALSE(sent.empty());
  EXPECT_FALSE(sent.back().enable);
  EXPECT_EQ(sent.back().ma, std::vector<int>(5, 0));
}

class CoilsCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        testing::freshDir(std::string("coils_cli_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  std::string log() const { return (dir_ / "commands.csv").string(); }
  testing::ProcessResult coils(const Emulator& emulator, const std::string& args) const {
    return runFerro("coils --port " + emulator.path() + " --reply-timeout-ms 50 " + args);
  }
  std::filesystem::path dir_;
};

TEST_F(CoilsCliTest, SetHoldsTheCurrentsAndPrintsWhatTheDspMeasured) {
  Emulator emulator({"--log", log()});
  const auto r = coils(emulator, "--set 1=0.5,3=-0.5 --hold-s 0.3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "step 1 of 1, 0.000-0.300 s: sent +0.500 +0.000 -0.500 +0.000 +0.000 A; "
                       "measured +0.500 +0.000 -0.500 +0.000 +0.000 A"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "coils commanded to zero")) << r.output;
  EXPECT_TRUE(contains(stop(emulator), "coils at zero"));
  const auto sent = commands(log());
  ASSERT_EQ(sent.size(), 1u + 15u + 1u);  // the greeting, 0.3 s of 20 ms cycles, the closing zero
  EXPECT_FALSE(sent.front().enable);
  for (std::size_t i = 1; i + 1 < sent.size(); ++i) {
    EXPECT_TRUE(sent[i].enable);
    EXPECT_EQ(sent[i].ma, (std::vector<int>{500, 0, -500, 0, 0})) << i;
  }
  expectEndsDisabledAtZero(sent);
}

TEST_F(CoilsCliTest, CurrentsBeyondTheLimitAreRefusedBeforeAnythingIsSent) {
  Emulator emulator({"--log", log()});
  const std::string sequence =
      testing::writeFile(dir_ / "steps.csv", "t_s,i1_a,i2_a,i3_a,i4_a,i5_a\n0,1,0,0,0,0\n0.5,0,3,0,0,0\n1,0,0,0,0,0\n");
  struct Case {
    std::string args;
    std::string message;
  };
  for (const Case& c :
       {Case{"--set 1=2.6", "coil 1 at 2.6 A is beyond the rig's limit of 2.5 A"},
        Case{"--pulse 2 --pulse-a -3", "coil 2 at -3 A is beyond the rig's limit of 2.5 A"},
        Case{"--sequence " + sequence, sequence + ": line 3: column 'i2_a': 3 A is beyond the rig's limit of 2.5 A"},
        Case{"--set 1=1 --rig /nonexistent.yaml", "/nonexistent.yaml"}, Case{"--set 1=nan", "not a finite number"},
        Case{"--set 6=1", "no coil '6'"}, Case{"--set 1=1,1=2", "coil 1 is named twice"}}) {
    const auto r = coils(emulator, c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << c.args << "\n" << r.output;
  }
  stop(emulator);
  EXPECT_TRUE(commands(log()).empty()) << "not even the greeting";
}

TEST_F(CoilsCliTest, ModesAreExclusiveAndOneIsNeeded) {
  for (const char* args : {"", "--set 1=1 --pulse 2", "--pulse 1 --ramp-s 1", "--sequence x.csv --hold-s 1",
                           "--set 1=1 --pulse-a 1", "--pulse 0", "--set 1=1 --hold-s 0", "--set 1=1 --hold-s nan"}) {
    const auto r = runFerro(std::string("coils --port /dev/null ") + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  }
  // The cycle log written over the sequence it plays: refused before the port is opened.
  const std::string sequence =
      testing::writeFile(dir_ / "kept.csv", "t_s,i1_a,i2_a,i3_a,i4_a,i5_a\n0,1,0,0,0,0\n0.2,0,0,0,0,0\n");
  const auto over = runFerro("coils --port /dev/null --sequence " + sequence + " --log " + sequence);
  EXPECT_EQ(over.exit_code, 2) << over.output;
  EXPECT_TRUE(contains(over.output, "is the --sequence it would be made from")) << over.output;
  EXPECT_EQ(testing::lines(sequence).front(), "t_s,i1_a,i2_a,i3_a,i4_a,i5_a");
  const auto help = runFerro("coils --help");
  for (const char* option : {"--set", "--hold-s", "--ramp-s", "--sequence", "--pulse", "--pulse-a", "--log", "--rig"}) {
    EXPECT_TRUE(contains(help.output, option)) << option;
  }
}

TEST_F(CoilsCliTest, ASequenceIsDrivenStepByStepAndLoggedEveryCycle) {
  Emulator emulator({"--log", log()});
  const std::string sequence = testing::writeFile(
      dir_ / "steps.csv", "t_s,i1_a,i2_a,i3_a,i4_a,i5_a\n0,1,0,0,0,0\n0.2,0,-1.25,0,0,0\n0.4,0,0,0,0,0\n");
  const std::string cycles = (dir_ / "cycles.csv").string();
  const auto r = coils(emulator, "--sequence " + sequence + " --log " + cycles);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "step 1 of 2, 0.000-0.200 s: sent +1.000")) << r.output;
  EXPECT_TRUE(contains(r.output, "step 2 of 2, 0.200-0.400 s: sent +0.000 -1.250")) << r.output;
  stop(emulator);
  const auto sent = commands(log());
  ASSERT_EQ(sent.size(), 22u);
  for (std::size_t i = 1; i <= 10; ++i) EXPECT_EQ(sent[i].ma, (std::vector<int>{1000, 0, 0, 0, 0})) << i;
  for (std::size_t i = 11; i <= 20; ++i) EXPECT_EQ(sent[i].ma, (std::vector<int>{0, -1250, 0, 0, 0})) << i;
  expectEndsDisabledAtZero(sent);
  const auto logged = testing::lines(cycles);
  ASSERT_EQ(logged.size(), 21u);
  EXPECT_EQ(logged[0], "t_s,step,i1_a,i2_a,i3_a,i4_a,i5_a,meas_i1_a,meas_i2_a,meas_i3_a,meas_i4_a,meas_i5_a");
  EXPECT_EQ(logged[12], "0.2200,2,0.0000,-1.2500,0.0000,0.0000,0.0000,0.0000,-1.2500,0.0000,0.0000,0.0000");
}

TEST_F(CoilsCliTest, APulseIsOneCoilAloneForAMoment) {
  Emulator emulator({"--log", log()});
  const auto r = coils(emulator, "--pulse 4 --pulse-a -0.8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  stop(emulator);
  const auto sent = commands(log());
  ASSERT_EQ(sent.size(), 1u + 10u + 1u);  // 0.2 s
  for (std::size_t i = 1; i <= 10; ++i) EXPECT_EQ(sent[i].ma, (std::vector<int>{0, 0, 0, -800, 0})) << i;
  expectEndsDisabledAtZero(sent);
}

TEST_F(CoilsCliTest, ARampRisesAndFallsLinearly) {
  Emulator emulator({"--log", log()});
  const auto r = coils(emulator, "--set 5=2 --ramp-s 0.2 --hold-s 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  stop(emulator);
  const auto sent = commands(log());
  ASSERT_EQ(sent.size(), 1u + 25u + 1u);
  for (std::size_t k = 0; k < 25; ++k) {
    const double t = 0.02 * static_cast<double>(k);
    const double expected = t < 0.2 ? 2.0 * t / 0.2 : t < 0.3 ? 2.0 : 2.0 * (1.0 - (t - 0.3) / 0.2);
    EXPECT_NEAR(sent[k + 1].ma[4], expected * 1000.0, 1.0) << k;
  }
}

TEST_F(CoilsCliTest, SigintZeroesTheCoils) {
  Emulator emulator({"--log", log()});
  ChildProcess process(
      {"coils", "--port", emulator.path(), "--reply-timeout-ms", "50", "--set", "2=1.5", "--hold-s", "60"});
  for (int i = 0; i < 1000 && commands(log()).size() < 20; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  process.signal(SIGINT);
  const std::string output = process.readAll(Emulator::kTimeoutS);
  EXPECT_EQ(process.wait(Emulator::kTimeoutS), 1) << output;
  EXPECT_TRUE(contains(output, "stopped by SIGINT")) << output;
  EXPECT_TRUE(contains(output, "coils commanded to zero")) << output;
  stop(emulator);
  expectEndsDisabledAtZero(commands(log()));
}

TEST_F(CoilsCliTest, ADspFaultStopsTheDriveWithTheCoilsZeroed) {
  Emulator emulator({"--log", log(), "--overcurrent-after", "5"});
  const auto r = coils(emulator, "--set 1=1 --hold-s 1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "dsp_fault")) << r.output;
  EXPECT_TRUE(contains(r.output, "coils commanded to zero")) << r.output;
  stop(emulator);
  const auto sent = commands(log());
  EXPECT_EQ(sent.size(), 7u);  // the greeting, 4 good cycles, the one that tripped, the closing zero
  expectEndsDisabledAtZero(sent);
}

TEST_F(CoilsCliTest, ACoilThatMeasuresNothingIsPointedOut) {
  Emulator emulator({"--dead-coil", "3"});
  const auto r = coils(emulator, "--set 3=1,4=1 --hold-s 0.2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "coil 3 measured +0.000 A of +1.000 A")) << r.output;
  EXPECT_FALSE(contains(r.output, "coil 4 measured")) << r.output;
  stop(emulator);
}

}  // namespace
}  // namespace ferro::app
