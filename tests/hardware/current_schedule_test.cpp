// CurrentSchedule (what `ferro coils` plays) and driveSchedule on fakes: steps, ramps, the end,
// every current within the limit or refused, one command per cycle, and zero currents with the
// coils disabled at the end and on every early stop.

#include <cmath>
#include <csignal>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/hardware/current_schedule.hpp"
#include "ferro/hardware/schedule_drive.hpp"
#include "ferro/hardware/stop_signal.hpp"

namespace ferro::hardware {
namespace {

constexpr double kLimitA = 2.5;
constexpr double kPeriod = 0.02;

Currents coil(int index, double amps) {
  Currents c = Currents::Zero();
  c(index) = amps;
  return c;
}

void expectRefused(const std::function<void()>& build, const std::string& part) {
  try {
    build();
    FAIL() << "accepted; expected a refusal naming '" << part << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(CurrentScheduleTest, StepsHoldUntilTheNextAndRampsAreLinear) {
  const CurrentSchedule s({CurrentStep{0.0, 0.0, coil(0, 1.0)}, CurrentStep{1.0, 0.5, coil(1, -2.0)}}, 3.0, kLimitA);
  EXPECT_EQ(s.at(0.0), coil(0, 1.0));
  EXPECT_EQ(s.at(0.999), coil(0, 1.0));
  const Currents mid = s.at(1.25);  // half-way from coil 1 at 1 A to coil 2 at -2 A
  EXPECT_DOUBLE_EQ(mid(0), 0.5);
  EXPECT_DOUBLE_EQ(mid(1), -1.0);
  EXPECT_EQ(s.at(1.5), coil(1, -2.0));
  EXPECT_EQ(s.at(2.999), coil(1, -2.0));
  EXPECT_EQ(s.at(3.0), Currents::Zero());
  EXPECT_EQ(s.at(-1.0), Currents::Zero());
  EXPECT_EQ(s.stepAt(0.5), 0);
  EXPECT_EQ(s.stepAt(1.0), 1);
  EXPECT_EQ(s.stepAt(3.0), -1);
  EXPECT_DOUBLE_EQ(s.stepEndS(0), 1.0);
  EXPECT_DOUBLE_EQ(s.stepEndS(1), 3.0);
}

TEST(CurrentScheduleTest, AHoldRampsUpAndBackDownAndAPulseIsOneCoilAtOnce) {
  const CurrentSchedule hold = CurrentSchedule::hold(coil(2, 2.0), 1.0, 0.5, kLimitA);
  EXPECT_DOUBLE_EQ(hold.endS(), 2.0);
  EXPECT_DOUBLE_EQ(hold.at(0.25)(2), 1.0);
  EXPECT_DOUBLE_EQ(hold.at(1.0)(2), 2.0);
  EXPECT_DOUBLE_EQ(hold.at(1.75)(2), 1.0);
  EXPECT_EQ(CurrentSchedule::hold(coil(2, 2.0), 1.0, 0.0, kLimitA).steps().size(), 1u);
  const CurrentSchedule pulse = CurrentSchedule::pulse(4, -1.5, 0.2, kLimitA);
  EXPECT_EQ(pulse.at(0.0), coil(4, -1.5));
  EXPECT_EQ(pulse.at(0.2), Currents::Zero());
}

TEST(CurrentScheduleTest, CurrentsBeyondTheLimitAndBadTimesAreRefused) {
  expectRefused([] { CurrentSchedule::hold(coil(1, 2.6), 1.0, 0.0, kLimitA); },
                "coil 2 at 2.6 A is beyond the rig's limit of 2.5 A");
  expectRefused([] { CurrentSchedule::pulse(0, -3.0, 0.2, kLimitA); }, "beyond the rig's limit");
  expectRefused([] { CurrentSchedule::hold(coil(0, std::nan("")), 1.0, 0.0, kLimitA); }, "not finite");
  expectRefused([] { CurrentSchedule::hold(coil(0, 1.0), 0.0, 0.0, kLimitA); }, "hold time must be positive");
  expectRefused([] { CurrentSchedule::pulse(5, 1.0, 0.2, kLimitA); }, "no coil 6");
  expectRefused(
      [] {
        CurrentSchedule({CurrentStep{1.0, 0.0, coil(0, 1)}, CurrentStep{0.5, 0.0, coil(0, 0)}}, 2.0, kLimitA);
      },
      "step 2: starts at 0.5 s, before");
  expectRefused(
      [] {
        CurrentSchedule({CurrentStep{0.0, 1.0, coil(0, 1)}, CurrentStep{0.5, 0.0, coil(0, 0)}}, 2.0, kLimitA);
      },
      "step 2");
  expectRefused([] { CurrentSchedule({CurrentStep{0.0, 1.0, coil(0, 1)}}, 0.5, kLimitA); }, "ends at 0.5 s");
  expectRefused([] { CurrentSchedule({}, 1.0, kLimitA); }, "at least one step");
}

class FakeClock final : public LoopClock {
 public:
  double period() const override { return kPeriod; }
  double now() override { return t_; }
  bool waitForCycle(long k) override {
    if (on_wait) on_wait(k);
    t_ = static_cast<double>(k) * kPeriod;
    return true;
  }
  std::function<void(long)> on_wait;

 private:
  double t_ = 0.0;
};

class FakeDriver final : public CoilDriver {
 public:
  bool send(const Currents& currents) override {
    if (safe_) return false;
    if (static_cast<int>(sent.size()) == fail_at) {
      status_.fault = DriverFault::kDspFault;
      status_.detail = "over-current";
      safeStop();
      return false;
    }
    sent.push_back(currents);
    status_.sent = currents;
    status_.measured = currents * 0.99;
    return true;
  }
  void safeStop() noexcept override {
    safe_ = true;
    status_.sent.setZero();
    status_.measured.setZero();
  }
  bool safe() const override { return safe_; }
  const DriverStatus& status() const override { return status_; }

  std::vector<Currents> sent;
  int fail_at = -1;

 private:
  bool safe_ = false;
  DriverStatus status_;
};

class Cycles final : public DriveObserver {
 public:
  void onCycle(const DriveCycle& c) override {
    if (throw_at == static_cast<int>(seen.size())) throw std::runtime_error("the disk is full");
    seen.push_back(c);
  }
  std::vector<DriveCycle> seen;
  int throw_at = -1;
};

TEST(ScheduleDriveTest, OneCommandPerCycleUntilTheEndThenTheCoilsAreSafe) {
  const CurrentSchedule s({CurrentStep{0.0, 0.0, coil(0, 1.0)}, CurrentStep{0.1, 0.0, coil(2, -1.0)}}, 0.2, kLimitA);
  FakeClock clock;
  FakeDriver driver;
  Cycles cycles;
  const DriveResult r = driveSchedule(s, driver, clock, cycles, nullptr);
  EXPECT_EQ(r.reason, StopReason::kCompleted);
  EXPECT_EQ(r.cycles, 10);
  ASSERT_EQ(driver.sent.size(), 10u);
  for (int k = 0; k < 10; ++k)
    EXPECT_EQ(driver.sent[static_cast<size_t>(k)], k < 5 ? coil(0, 1.0) : coil(2, -1.0)) << k;
  ASSERT_EQ(cycles.seen.size(), 10u);
  EXPECT_EQ(cycles.seen[4].step, 0);
  EXPECT_EQ(cycles.seen[5].step, 1);
  EXPECT_DOUBLE_EQ(cycles.seen[5].measured(2), -0.99);
  EXPECT_TRUE(driver.safe());
  EXPECT_EQ(r.driver.sent, Currents::Zero());
  EXPECT_NE(r.message.find("drove 2 steps over 0.200 s (10 cycles)"), std::string::npos) << r.message;
}

TEST(ScheduleDriveTest, ASignalADriverFaultAndAnErrorEachLeaveTheCoilsSafe) {
  const CurrentSchedule s = CurrentSchedule::hold(coil(1, 2.0), 1.0, 0.0, kLimitA);
  {
    const StopSignal stop;
    FakeClock clock;
    clock.on_wait = [](long k) {
      if (k == 7) std::raise(SIGINT);
    };
    FakeDriver driver;
    Cycles cycles;
    const DriveResult r = driveSchedule(s, driver, clock, cycles, &stop);
    EXPECT_EQ(r.reason, StopReason::kSignal);
    EXPECT_EQ(r.message, "stopped by SIGINT");
    EXPECT_EQ(driver.sent.size(), 7u);
    EXPECT_TRUE(driver.safe());
  }
  {
    FakeClock clock;
    FakeDriver driver;
    driver.fail_at = 3;
    Cycles cycles;
    const DriveResult r = driveSchedule(s, driver, clock, cycles, nullptr);
    EXPECT_EQ(r.reason, StopReason::kDriverFault);
    EXPECT_NE(r.message.find("dsp_fault"), std::string::npos) << r.message;
    EXPECT_TRUE(driver.safe());
  }
  {
    FakeClock clock;
    FakeDriver driver;
    Cycles cycles;
    cycles.throw_at = 2;
    const DriveResult r = driveSchedule(s, driver, clock, cycles, nullptr);
    EXPECT_EQ(r.reason, StopReason::kError);
    EXPECT_EQ(r.message, "the disk is full");
    EXPECT_TRUE(driver.safe());
  }
}

}  // namespace
}  // namespace ferro::hardware
