// SerialCoilDriver against DspEmulator over a real pseudo-terminal: commands arrive clamped,
// and every injected fault (replies dropped, corrupted, late; a hung DSP; an over-current; the
// watchdog; the device vanishing) puts the driver into its safe state within two cycles,
// with the emulator's coils at zero.

#include <atomic>
#include <cctype>
#include <chrono>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "ferro/hardware/coil_health.hpp"
#include "ferro/sim/dsp_emulator.hpp"
#include "ferro/hardware/serial_coil_driver.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::sim {
namespace {

using namespace std::chrono_literals;

constexpr double kLimitA = 2.5;

/// The emulator served on its own thread; state() only once stopped.
class EmulatorThread {
 public:
  explicit EmulatorThread(const DspEmulatorSettings& settings) : emulator_(settings) {
    thread_ = std::thread([this] {
      while (!stop_) {
        idle_ = paused_.load();
        if (idle_) {
          std::this_thread::sleep_for(1ms);
        } else {
          emulator_.serve(0.002);
        }
      }
    });
  }
  ~EmulatorThread() { stop(); }

  const std::string& path() const { return emulator_.path(); }
  /// Returns once the emulator is (or is no longer) idle.
  void pause(bool paused) {
    paused_ = paused;
    while (idle_ != paused) std::this_thread::sleep_for(1ms);
  }
  const DspState& stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return emulator_.state();
  }

 private:
  DspEmulator emulator_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> paused_{false};
  std::atomic<bool> idle_{false};
  std::thread thread_;
};

/// Generous timeouts: a test machine busy with other tests must not look like a dead link.
hardware::SerialCoilDriverSettings patientDriver() {
  hardware::SerialCoilDriverSettings s;
  s.reply_timeout_s = 0.03;
  return s;
}

DspEmulatorSettings emulatorWith(const FaultInjection& faults, double watchdog_s = 1.0) {
  DspEmulatorSettings s;
  s.max_current_a = kLimitA;
  s.watchdog_s = watchdog_s;
  s.faults = faults;
  return s;
}

/// Sends a command per cycle until the driver refuses; returns the cycle (0-based) that it did
/// at, or -1 when it never did within `cycles`.
int cyclesUntilSafe(hardware::SerialCoilDriver& driver, int cycles) {
  for (int k = 0; k < cycles; ++k) {
    if (!driver.send(Currents::Constant(0.5 + 0.01 * k))) return k;
  }
  return -1;
}

TEST(SerialLinkTest, CommandsArriveClampedAndAreAcknowledged) {
  EmulatorThread emulator(emulatorWith(FaultInjection{}));
  {
    hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
    Currents currents;
    currents << 3.0, -7.0, 1.2346, -0.5, 0.0;
    ASSERT_TRUE(driver.send(currents));
    EXPECT_DOUBLE_EQ(driver.status().sent(0), 2.5);
    EXPECT_DOUBLE_EQ(driver.status().sent(1), -2.5);
    EXPECT_DOUBLE_EQ(driver.status().measured(2), 1.235);
    EXPECT_EQ(driver.status().missing_replies, 0);
    EXPECT_FALSE(driver.safe());
  }
  // Closing the driver disabled the coils.
  const DspState& s = emulator.stop();
  EXPECT_EQ(s.commands, 3);  // greeting, command, closing
  EXPECT_FALSE(s.last_command.enable);
  EXPECT_EQ(s.coils, (hardware::protocol::CoilMilliamps{}));
  EXPECT_EQ(s.rejected_frames, 0);
}

TEST(SerialLinkTest, ACoilWithAnOpenWindingMeasuresNothingAndIsFoundDead) {
  FaultInjection faults;
  faults.dead_coil = 3;
  EmulatorThread emulator(emulatorWith(faults));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  hardware::CoilHealth health(hardware::CoilHealthSettings{});
  const Currents command = Currents::Constant(1.0);
  double found_at = -1.0;
  for (int k = 0; k < 20 && found_at < 0.0; ++k) {
    ASSERT_TRUE(driver.send(command));
    EXPECT_EQ(driver.status().measured(3), 0.0);
    EXPECT_DOUBLE_EQ(driver.status().measured(0), 1.0);
    // The loop's cycle time, not the wall clock: this checks the driver's numbers only.
    if (health.update(driver.status().sent, driver.status().measured, k * 0.02)[3]) found_at = k * 0.02;
  }
  EXPECT_NEAR(found_at, hardware::CoilHealthSettings{}.dead_after_s, 1e-9);
  EXPECT_FALSE(driver.safe());  // a dead coil is no driver fault: the run goes on without it
  for (int c : {0, 1, 2, 4}) EXPECT_FALSE(health.dead(c));
}

struct FaultCase {
  const char* name;
  FaultInjection faults;
  hardware::DriverFault expected;
  /// The hung DSP does not take the last command; its watchdog zeroes the coils.
  bool dsp_hangs = false;
};

class InjectedFaultTest : public ::testing::TestWithParam<FaultCase> {};

TEST_P(InjectedFaultTest, PutsTheDriverInItsSafeStateWithinTwoCycles) {
  const FaultCase& c = GetParam();
  constexpr int kGoodCycles = 4;
  FaultInjection faults = c.faults;
  // The greeting is the first command.
  faults.after_commands = kGoodCycles + 1;
  if (faults.stop_after_commands == 0) faults.stop_after_commands = kGoodCycles + 1;
  if (faults.overcurrent_after_commands == 0) faults.overcurrent_after_commands = kGoodCycles + 1;
  const double watchdog_s = 0.05;
  EmulatorThread emulator(emulatorWith(faults, c.dsp_hangs ? watchdog_s : 1.0));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  const int safe_at = cyclesUntilSafe(driver, kGoodCycles + 10);
  ASSERT_GE(safe_at, kGoodCycles) << c.name;
  EXPECT_LT(safe_at, kGoodCycles + 2) << c.name;
  EXPECT_TRUE(driver.safe());
  EXPECT_EQ(driver.status().fault, c.expected) << driver.status().detail;
  EXPECT_EQ(driver.status().sent, Currents::Zero());
  EXPECT_FALSE(driver.send(Currents::Constant(1.0)));  // and stays safe

  if (c.dsp_hangs) std::this_thread::sleep_for(std::chrono::duration<double>(2 * watchdog_s));
  const DspState& s = emulator.stop();
  EXPECT_EQ(s.coils, (hardware::protocol::CoilMilliamps{})) << c.name;
  EXPECT_FALSE(s.enabled);
  if (!c.dsp_hangs) {
    EXPECT_FALSE(s.last_command.enable) << "the driver's last word is: coils off";
  }
}

FaultInjection drop() {
  FaultInjection f;
  f.drop_probability = 1.0;
  return f;
}
FaultInjection corrupt() {
  FaultInjection f;
  f.corrupt_probability = 1.0;
  return f;
}
FaultInjection late() {
  FaultInjection f;
  f.delay_probability = 1.0;
  f.delay_s = 0.05;  // beyond the 30 ms reply timeout
  return f;
}
FaultInjection hang() {
  FaultInjection f;
  f.stop_after_commands = 0;  // set relative to the good cycles in the test
  return f;
}
FaultInjection overCurrent() {
  FaultInjection f;
  f.overcurrent_after_commands = 0;
  return f;
}

INSTANTIATE_TEST_SUITE_P(Faults, InjectedFaultTest,
                         ::testing::Values(FaultCase{"dropped replies", drop(), hardware::DriverFault::kLinkDead},
                                           FaultCase{"corrupt replies", corrupt(), hardware::DriverFault::kLinkDead},
                                           FaultCase{"late replies", late(), hardware::DriverFault::kLinkDead},
                                           FaultCase{"hung DSP", hang(), hardware::DriverFault::kLinkDead, true},
                                           FaultCase{"over-current", overCurrent(), hardware::DriverFault::kDspFault}),
                         [](const ::testing::TestParamInfo<FaultCase>& param_info) {
                           std::string name = param_info.param.name;
                           for (char& ch : name) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
                           return name;
                         });

TEST(SerialLinkTest, TheDspWatchdogFiresWhenCommandsComeTooSlowly) {
  EmulatorThread emulator(emulatorWith(FaultInjection{}, 0.04));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  ASSERT_TRUE(driver.send(Currents::Constant(1.0)));
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(driver.send(Currents::Constant(1.0)));
  EXPECT_EQ(driver.status().fault, hardware::DriverFault::kWatchdog);
  EXPECT_NE(driver.status().dsp_faults & hardware::protocol::kFaultWatchdog, 0);
  EXPECT_EQ(emulator.stop().watchdog_trips, 1);
}

TEST(SerialLinkTest, OneLateReplyIsToleratedAndCounted) {
  EmulatorThread emulator(emulatorWith(FaultInjection{}));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  ASSERT_TRUE(driver.send(Currents::Constant(0.1)));
  emulator.pause(true);
  EXPECT_TRUE(driver.send(Currents::Constant(0.2)));  // no reply in time: tolerated once
  emulator.pause(false);
  EXPECT_TRUE(driver.send(Currents::Constant(0.3)));  // the late reply comes first, then this one's
  EXPECT_TRUE(driver.send(Currents::Constant(0.4)));
  EXPECT_FALSE(driver.safe());
  EXPECT_EQ(driver.status().missing_replies, 1);
  EXPECT_EQ(driver.status().late_replies, 1);
  EXPECT_DOUBLE_EQ(driver.status().measured(0), 0.4);
}

/// Every reply 40 ms late: after its command's 30 ms wait, before the next command 20 ms later.
TEST(SerialLinkTest, RepliesThatComeBeforeTheNextCommandKeepTheLinkUpToALimit) {
  FaultInjection faults;
  faults.after_commands = 2;  // the greeting and one command in time
  faults.delay_probability = 1.0;
  faults.delay_s = 0.04;
  EmulatorThread emulator(emulatorWith(faults));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  ASSERT_TRUE(driver.send(Currents::Constant(0.1)));
  const int limit = hardware::SerialCoilDriverSettings{}.max_late_replies;
  int sent = 0;
  while (driver.send(Currents::Constant(0.2)) && sent < 20) {
    ++sent;
    std::this_thread::sleep_for(20ms);
  }
  // Each reply answered its command late; the link goes on until `limit` came so in a row.
  EXPECT_EQ(sent, limit);
  EXPECT_EQ(driver.status().fault, hardware::DriverFault::kLinkDead);
  EXPECT_NE(std::string(driver.status().detail).find("persistently late"), std::string::npos) << driver.status().detail;
  EXPECT_GE(driver.status().late_replies, limit);
}

/// A late reply that reports the DSP's fault stops the link as a timely one would.
TEST(SerialLinkTest, AFaultInALateReplyPutsTheDriverInItsSafeState) {
  FaultInjection faults;
  faults.after_commands = 2;
  faults.delay_probability = 1.0;
  faults.delay_s = 0.04;
  faults.overcurrent_after_commands = 3;  // the greeting, one in time, one late; then a trip
  EmulatorThread emulator(emulatorWith(faults));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  ASSERT_TRUE(driver.send(Currents::Constant(0.1)));
  int sent = 0;
  while (driver.send(Currents::Constant(0.2)) && sent < 20) {
    ++sent;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_LT(sent, hardware::SerialCoilDriverSettings{}.max_late_replies);
  EXPECT_EQ(driver.status().fault, hardware::DriverFault::kDspFault) << driver.status().detail;
  EXPECT_NE(driver.status().dsp_faults, 0);
}

/// The same replies without the pause between commands: each comes during the next one's wait,
/// when that one went out unanswered too — two in a row, dead (as InjectedFaultTest's late replies).
TEST(SerialLinkTest, RepliesLaterThanTheNextCommandAreNoReplies) {
  FaultInjection faults;
  faults.after_commands = 2;
  faults.delay_probability = 1.0;
  faults.delay_s = 0.04;
  EmulatorThread emulator(emulatorWith(faults));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  ASSERT_TRUE(driver.send(Currents::Constant(0.1)));
  EXPECT_TRUE(driver.send(Currents::Constant(0.2)));
  EXPECT_FALSE(driver.send(Currents::Constant(0.2)));
  EXPECT_EQ(driver.status().fault, hardware::DriverFault::kLinkDead);
}

TEST(SerialLinkTest, CurrentsThatAreNotFiniteAreNeverSent) {
  EmulatorThread emulator(emulatorWith(FaultInjection{}));
  hardware::SerialCoilDriver driver(emulator.path(), kLimitA, patientDriver());
  ASSERT_TRUE(driver.send(Currents::Constant(1.0)));
  Currents bad = Currents::Constant(1.0);
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(driver.send(bad));
  EXPECT_EQ(driver.status().fault, hardware::DriverFault::kBadCommand);
  const DspState& s = emulator.stop();
  EXPECT_FALSE(s.last_command.enable);
  EXPECT_EQ(s.coils, (hardware::protocol::CoilMilliamps{}));
}

TEST(SerialLinkTest, ADeviceThatGoesAwayIsADeadLink) {
  auto emulator = std::make_unique<EmulatorThread>(emulatorWith(FaultInjection{}));
  hardware::SerialCoilDriver driver(emulator->path(), kLimitA, patientDriver());
  ASSERT_TRUE(driver.send(Currents::Constant(1.0)));
  emulator.reset();
  EXPECT_FALSE(driver.send(Currents::Constant(1.0)));
  EXPECT_EQ(driver.status().fault, hardware::DriverFault::kLinkDead);
}

TEST(SerialLinkTest, BadPortsAreRejectedWithTheirName) {
  try {
    hardware::SerialCoilDriver driver("/nonexistent/ttyUSB9", kLimitA);
    FAIL() << "opened a port that does not exist";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ttyUSB9"), std::string::npos) << e.what();
  }
  EXPECT_THROW(hardware::SerialCoilDriver("/dev/null", kLimitA), InputError);
  // A baud rate termios does not offer is the caller's mistake (`ferro rig` checks --baud).
  hardware::SerialCoilDriverSettings odd;
  odd.baud = 12345;
  EXPECT_THROW(hardware::SerialCoilDriver("/dev/null", kLimitA, odd), std::invalid_argument);
  hardware::SerialCoilDriverSettings never_late;
  never_late.max_late_replies = 0;
  EXPECT_THROW(hardware::SerialCoilDriver("/dev/null", kLimitA, never_late), std::invalid_argument);
}

TEST(SerialLinkTest, ASilentPortAndABusyPortAreRuntimeFaults) {
  DspEmulator silent(emulatorWith(FaultInjection{}));  // never served
  hardware::SerialCoilDriverSettings quick;
  quick.reply_timeout_s = 0.005;
  try {
    hardware::SerialCoilDriver driver(silent.path(), kLimitA, quick);
    FAIL() << "a port nobody answers on was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("does not answer"), std::string::npos) << e.what();
  }
  EmulatorThread emulator(emulatorWith(FaultInjection{}));
  hardware::SerialCoilDriver first(emulator.path(), kLimitA, patientDriver());
  EXPECT_THROW(hardware::SerialCoilDriver(emulator.path(), kLimitA, patientDriver()), std::runtime_error);
}

}  // namespace
}  // namespace ferro::sim
