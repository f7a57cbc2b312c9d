// RigLoop's schedule and interlocks on fakes (a virtual clock, a scripted camera, controller
// and driver), and once on the simulated rig: every stop commands zero, and every stop but the
// planned end is reported as a last cycle whose currents are those zeros.

#include <cmath>
#include <csignal>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/estimation/estimator.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::hardware {
namespace {

constexpr double kPeriod = 0.02;

class FakeClock final : public LoopClock {
 public:
  double period() const override { return kPeriod; }
  double now() override { return t_; }
  bool waitForCycle(long k) override {
    if (on_wait && !on_wait(k)) return false;
    t_ = std::max(t_, static_cast<double>(k) * kPeriod);
    return true;
  }
  /// A slow stage: time passes inside the cycle.
  void advance(double s) { t_ += s; }
  /// Returning false makes the wait look cut short by a signal.
  std::function<bool(long)> on_wait;

 private:
  double t_ = 0.0;
};

class FakeSource final : public ObservationSource {
 public:
  bool grab(double now_s) override {
    if (grabs_ == end_at) return false;
    if (grabs_ == throw_at) throw std::runtime_error("the camera caught fire");
    t_ = now_s;
    ++grabs_;
    return true;
  }
  const estimation::Observation& track() override {
    observation_.t_s = grabs_ > old_after ? t_ - lag_per_frame_s * static_cast<double>(grabs_ - old_after) : t_;
    observation_.lost = grabs_ > lose_after || (lose_every_other && grabs_ % 2 == 0);
    observation_.confidence = 1.0;
    observation_.droplet_position = Vec2(1e-3, 0.0);
    return observation_;
  }
  const Frame* frame() const override { return nullptr; }
  std::int64_t droppedFrames() const override { return 3; }

  /// Frames from this one on (1-based) show no droplet.
  long lose_after = std::numeric_limits<long>::max();
  /// Every even frame shows no droplet.
  bool lose_every_other = false;
  /// After this frame (1-based) each frame is lag_per_frame_s older than the one before when
  /// grabbed: a camera falling behind.
  long old_after = std::numeric_limits<long>::max();
  double lag_per_frame_s = 0.0;
  long end_at = -1;
  long throw_at = -1;

 private:
  long grabs_ = 0;
  double t_ = 0.0;
  estimation::Observation observation_;
};

class FakeDriver final : public CoilDriver {
 public:
  bool send(const Currents& currents) override {
    if (safe_) return false;
    ++sends;
    if (sends == fail_at) {
      status_.fault = DriverFault::kLinkDead;
      status_.detail = "no reply to consecutive commands";
      safeStop();
      return false;
    }
    status_.sent = currents;
    // A healthy driver measures what it drives; dead coils measure nothing.
    status_.measured = currents;
    for (int c : dead_coils) status_.measured[c] = 0.0;
    return true;
  }
  void safeStop() noexcept override {
    safe_ = true;
    status_.sent.setZero();
    ++safe_stops;
  }
  bool safe() const override { return safe_; }
  const DriverStatus& status() const override { return status_; }

  int sends = 0;
  int safe_stops = 0;
  int fail_at = -1;
  std::vector<int> dead_coils;

 private:
  bool safe_ = false;
  DriverStatus status_;
};

class FakeController final : public control::Controller {
 public:
  const control::Command& step(const Estimate&, double) override {
    command_ = control::Command{};
    command_.currents = Currents::Constant(0.5);
    if (script) script(steps_, command_);
    ++steps_;
    return command_;
  }
  void reset() override {}
  std::string name() const override { return "fake"; }
  void takeOutCoil(int coil) override { taken_out.push_back({coil, steps_}); }
  const control::Reference* reference() const override { return followed; }
  const control::Reference* followed = nullptr;
  std::function<void(int, control::Command&)> script;
  /// (coil, steps made before the call), in the order the loop told.
  std::vector<std::pair<int, int>> taken_out;

 private:
  int steps_ = 0;
  control::Command command_;
};

struct Row {
  long cycle;
  double t_s;
  double seen_t_s;
  double used_t_s;
  Currents sent;
  StopReason stop;
  bool overrun;
  Currents commanded;
};

class Rows final : public CycleObserver {
 public:
  void onCycle(const CycleReport& r) override {
    rows.push_back(Row{r.cycle, r.t_s, r.seen.t_s, r.used.t_s, r.sent, r.stop, r.overrun, r.command.currents});
  }
  std::vector<Row> rows;
};

class RigLoopTest : public ::testing::Test {
 protected:
  RigLoopTest() : rig_(loadRig("paper")), map_(MonopoleFieldMap::fromRig(rig_)), estimator_(rig_, map_) {}

  RigLoopResult run(long cycles, const RigLoopSettings& settings = RigLoopSettings{}, const StopSignal* stop = nullptr,
                    const control::Reference* reference = nullptr) {
    controller_.followed = reference;
    RigLoop loop(rig_, RigParts{clock_, source_, driver_, nullptr}, estimator_, controller_, settings);
    return loop.run(cycles, rows_, stop);
  }
  /// The run ended with a stop row at `cycle` carrying zero currents, and the driver is safe.
  void expectStoppedAt(long cycle, StopReason reason) {
    ASSERT_FALSE(rows_.rows.empty());
    const Row& last = rows_.rows.back();
    EXPECT_EQ(last.cycle, cycle);
    EXPECT_EQ(last.stop, reason);
    EXPECT_EQ(last.sent, Currents::Zero());
    EXPECT_TRUE(driver_.safe());
    for (std::size_t i = 0; i + 1 < rows_.rows.size(); ++i) EXPECT_EQ(rows_.rows[i].stop, StopReason::kNone);
  }

  Rig rig_;
  MonopoleFieldMap map_;
  estimation::Estimator estimator_;
  FakeClock clock_;
  FakeSource source_;
  FakeDriver driver_;
  FakeController controller_;
  Rows rows_;
};

TEST_F(RigLoopTest, RunsEveryCycleOnScheduleAndZeroesTheCoilsAtTheEnd) {
  const RigLoopResult r = run(10);
  EXPECT_EQ(r.reason, StopReason::kCompleted);
  EXPECT_EQ(r.message, "ran all 10 cycles");
  EXPECT_FALSE(r.faulted());
  ASSERT_EQ(rows_.rows.size(), 10u);
  for (long k = 0; k < 10; ++k) {
    EXPECT_EQ(rows_.rows[static_cast<std::size_t>(k)].cycle, k);
    EXPECT_DOUBLE_EQ(rows_.rows[static_cast<std::size_t>(k)].t_s, k * kPeriod);
    EXPECT_EQ(rows_.rows[static_cast<std::size_t>(k)].sent, Currents::Constant(0.5));
  }
  EXPECT_EQ(driver_.sends, 10);
  EXPECT_TRUE(driver_.safe());
  EXPECT_EQ(r.overruns, 0);
  EXPECT_EQ(r.dropped_frames, 3);
}

TEST_F(RigLoopTest, ADryRunSendsZerosEveryCycleAndReportsWhatTheControllerCommanded) {
  RigLoopSettings s;
  s.dry_run = true;
  const RigLoopResult r = run(10, s);
  EXPECT_EQ(r.reason, StopReason::kCompleted);
  ASSERT_EQ(rows_.rows.size(), 10u);
  for (const Row& row : rows_.rows) {
    EXPECT_EQ(row.sent, Currents::Zero());
    EXPECT_EQ(row.commanded, Currents::Constant(0.5));
  }
  EXPECT_EQ(driver_.sends, 10) << "the link is exercised as in a real run";
  EXPECT_EQ(driver_.status().measured, Currents::Zero());
}

TEST_F(RigLoopTest, ADryRunNeitherFindsDeadCoilsNorStopsOnTheTrackingError) {
  // Every coil measures nothing and the droplet stays put while its reference leaves: with the
  // coils off both are what a healthy rig does, not faults.
  driver_.dead_coils = {0, 1, 2, 3, 4};
  const control::Reference reference(control::makeLine(Vec2(1e-3, 0.0), Vec2(20e-3, 0.0), 5e-3),
                                     control::DeformationSpec{});
  RigLoopSettings s;
  s.dry_run = true;
  s.tracking_error_limit_s = 0.5;
  const RigLoopResult r = run(200, s, nullptr, &reference);
  EXPECT_EQ(r.reason, StopReason::kCompleted) << r.message;
  EXPECT_TRUE(controller_.taken_out.empty());
  for (double at : r.coil_dead_at_s) EXPECT_LT(at, 0.0);
  // The same run on the coils stops on the tracking error.
  s.dry_run = false;
  FakeDriver driver;
  FakeClock clock;
  FakeSource source;
  estimation::Estimator estimator(rig_, map_);
  RigLoop loop(rig_, RigParts{clock, source, driver, nullptr}, estimator, controller_, s);
  const RigLoopResult on_the_coils = loop.run(200, rows_, nullptr);
  EXPECT_EQ(on_the_coils.reason, StopReason::kTrackingLost) << on_the_coils.message;
}

TEST_F(RigLoopTest, ADryRunStillStopsOnTheInterlocksItCanCheck) {
  controller_.script = [](int k, control::Command& c) {
    if (k == 4) c.currents(1) = 2.6;
  };
  RigLoopSettings s;
  s.dry_run = true;
  EXPECT_EQ(run(20, s).reason, StopReason::kControllerFault);
  expectStoppedAt(4, StopReason::kControllerFault);

  // Each further run on fresh parts (the estimator's clock starts again with the loop's).
  FakeController controller;
  {
    FakeClock clock;
    FakeDriver driver;
    FakeSource lost;
    lost.lose_after = 3;
    s.lost_droplet_limit_s = 0.1;
    estimation::Estimator estimator(rig_, map_);
    RigLoop loop(rig_, RigParts{clock, lost, driver, nullptr}, estimator, controller, s);
    const RigLoopResult r = loop.run(50, rows_, nullptr);
    EXPECT_EQ(r.reason, StopReason::kDropletLost) << r.message;
  }
  {
    FakeClock clock;
    FakeDriver driver;
    FakeSource source;
    s.workspace_radius_m = 0.8e-3;
    estimation::Estimator estimator(rig_, map_);
    RigLoop outside(rig_, RigParts{clock, source, driver, nullptr}, estimator, controller, s);
    const RigLoopResult r = outside.run(50, rows_, nullptr);
    EXPECT_EQ(r.reason, StopReason::kWorkspace) << r.message;
  }
}

TEST_F(RigLoopTest, ADropletLostForTheLimitStopsTheLoop) {
  source_.lose_after = 5;  // frames 6.. (cycle 5 on) are empty
  RigLoopSettings s;
  s.lost_droplet_limit_s = 0.1;
  const RigLoopResult r = run(50, s);
  EXPECT_EQ(r.reason, StopReason::kDropletLost);
  EXPECT_TRUE(r.faulted());
  expectStoppedAt(10, StopReason::kDropletLost);
  EXPECT_NE(r.message.find("not been seen"), std::string::npos) << r.message;
}

TEST_F(RigLoopTest, ADropletLeftBehindByItsReferenceStopsAsTrackingLost) {
  // The droplet stays at (1, 0) mm (a controller that goes nowhere); its reference leaves at
  // 5 mm/s, so it is 5 mm away at t = 1 s and the 0.5 s limit runs out by t = 1.5 s.
  const control::Reference reference(control::makeLine(Vec2(1e-3, 0.0), Vec2(20e-3, 0.0), 5e-3),
                                     control::DeformationSpec{});
  RigLoopSettings s;
  s.max_tracking_error_m = 5e-3;
  s.tracking_error_limit_s = 0.5;
  const RigLoopResult r = run(200, s, nullptr, &reference);
  EXPECT_EQ(r.reason, StopReason::kTrackingLost);
  EXPECT_TRUE(r.faulted());
  EXPECT_STREQ(toString(r.reason), "tracking_lost");
  ASSERT_FALSE(rows_.rows.empty());
  const double stopped_at = rows_.rows.back().t_s;
  EXPECT_GE(stopped_at, 1.5 - 1e-9);
  EXPECT_LE(stopped_at, 1.5 + 2 * kPeriod);
  expectStoppedAt(rows_.rows.back().cycle, StopReason::kTrackingLost);
  EXPECT_NE(r.message.find("from its reference"), std::string::npos) << r.message;
}

TEST_F(RigLoopTest, ADropletWithinTheTrackingErrorRunsOn) {
  // The reference stops 4.5 mm from the droplet: within the 5 mm, the run goes on.
  const control::Reference reference(control::makeLine(Vec2(1e-3, 0.0), Vec2(5.5e-3, 0.0), 5e-3),
                                     control::DeformationSpec{});
  RigLoopSettings s;
  s.tracking_error_limit_s = 0.5;
  EXPECT_EQ(run(200, s, nullptr, &reference).reason, StopReason::kCompleted);
}

TEST_F(RigLoopTest, ADropletOutsideTheDishsUsableRadiusStopsAsWorkspace) {
  RigLoopSettings s;
  s.workspace_radius_m = 0.8e-3;  // the fake droplet sits 1 mm from the centre
  const RigLoopResult r = run(50, s);
  EXPECT_EQ(r.reason, StopReason::kWorkspace);
  EXPECT_STREQ(toString(r.reason), "workspace");
  expectStoppedAt(0, StopReason::kWorkspace);
  EXPECT_NE(r.message.find("usable 0.80 mm"), std::string::npos) << r.message;
}

TEST_F(RigLoopTest, FewerThanTwoWorkingCoilsIsAControllerFault) {
  // Four open windings: the driver measures nothing where it drives. With one coil left no
  // controller can steer, and driving it on at full current only pulls the droplet to it.
  driver_.dead_coils = {0, 1, 2, 3};
  const RigLoopResult r = run(50, RigLoopSettings{});
  EXPECT_EQ(r.reason, StopReason::kControllerFault);
  EXPECT_NE(r.message.find("only 1 of the 5 coils work"), std::string::npos) << r.message;
  EXPECT_TRUE(driver_.safe());
}

TEST_F(RigLoopTest, OneDeadCoilLeavesTheLoopRunning) {
  driver_.dead_coils = {0};
  const RigLoopResult r = run(30, RigLoopSettings{});
  EXPECT_EQ(r.reason, StopReason::kCompleted) << r.message;
}

TEST_F(RigLoopTest, ACoilFoundDeadIsTakenOutOfTheControllerOnceBeforeItsNextStep) {
  driver_.dead_coils = {3};
  const RigLoopResult r = run(60, RigLoopSettings{});
  EXPECT_EQ(r.reason, StopReason::kCompleted) << r.message;
  ASSERT_EQ(controller_.taken_out.size(), 1u);
  EXPECT_EQ(controller_.taken_out[0].first, 3);
  // Told at the cycle the loop found it: the health check's time after the first send.
  const double found_s = r.coil_dead_at_s[3];
  ASSERT_GE(found_s, 0.0);
  EXPECT_EQ(controller_.taken_out[0].second, static_cast<int>(std::lround(found_s / kPeriod)));
  for (int c : {0, 1, 2, 4}) EXPECT_LT(r.coil_dead_at_s[static_cast<std::size_t>(c)], 0.0) << c;
}

TEST_F(RigLoopTest, ADropletLostInHalfTheFramesOfASecondStopsTheLoop) {
  // Every other frame lost: never two in a row, so the lost-for-a-time limit alone never trips.
  source_.lose_every_other = true;
  RigLoopSettings s;
  s.max_lost_view_fraction = 0.4;
  const RigLoopResult r = run(200, s);
  EXPECT_EQ(r.reason, StopReason::kDropletLost);
  EXPECT_NE(r.message.find("unseen in"), std::string::npos) << r.message;
}

TEST_F(RigLoopTest, FramesTooOldToShowTheDropletNowCountAsLost) {
  // Frame 6 on lag 12 ms more each: cycle 13's frame is the first over 100 ms old.
  source_.old_after = 5;
  source_.lag_per_frame_s = 0.012;
  RigLoopSettings s;
  s.lost_droplet_limit_s = 0.1;
  s.max_frame_age_s = 0.1;
  const RigLoopResult r = run(50, s);
  EXPECT_EQ(r.reason, StopReason::kDropletLost);
  expectStoppedAt(18, StopReason::kDropletLost);
  EXPECT_EQ(r.late_frames, 6);
  EXPECT_NE(r.message.find("168 ms old"), std::string::npos) << r.message;
}

TEST_F(RigLoopTest, FramesALittleLateAreUsed) {
  source_.old_after = 1;
  source_.lag_per_frame_s = 0.002;  // 98 ms late by the last of 50 cycles
  const RigLoopResult r = run(50);
  EXPECT_EQ(r.reason, StopReason::kCompleted);
  EXPECT_EQ(r.late_frames, 0);
}

TEST_F(RigLoopTest, NonFiniteOrExcessiveCurrentsStopTheLoopAtOnce) {
  controller_.script = [](int k, control::Command& c) {
    if (k == 3) c.currents(2) = std::numeric_limits<double>::quiet_NaN();
  };
  EXPECT_EQ(run(20).reason, StopReason::kControllerFault);
  expectStoppedAt(3, StopReason::kControllerFault);
  EXPECT_EQ(driver_.sends, 3);

  rows_.rows.clear();
  FakeClock clock;
  FakeDriver fresh;
  FakeController over;
  over.script = [](int k, control::Command& c) {
    if (k == 2) c.currents(0) = 2.6;
  };
  estimation::Estimator estimator(rig_, map_);
  RigLoop loop(rig_, RigParts{clock, source_, fresh, nullptr}, estimator, over);
  const RigLoopResult r = loop.run(20, rows_, nullptr);
  EXPECT_EQ(r.reason, StopReason::kControllerFault);
  EXPECT_NE(r.message.find("beyond the rig's"), std::string::npos) << r.message;
  EXPECT_EQ(fresh.sends, 2);
}

TEST_F(RigLoopTest, AControllerWithoutAUsableCommandForTheLimitStopsTheLoop) {
  controller_.script = [](int k, control::Command& c) {
    if (k >= 4) {
      c.currents.setZero();
      c.status = k % 2 == 0 ? control::SolveStatus::kSafeStop : control::SolveStatus::kFailed;
    }
  };
  RigLoopSettings s;
  s.controller_fault_limit_s = 0.06;
  EXPECT_EQ(run(30, s).reason, StopReason::kControllerFault);
  expectStoppedAt(7, StopReason::kControllerFault);
}

TEST_F(RigLoopTest, ADeadLinkStopsTheLoopWithZeroCurrentsLast) {
  driver_.fail_at = 3;
  const RigLoopResult r = run(20);
  EXPECT_EQ(r.reason, StopReason::kLinkDead);
  expectStoppedAt(2, StopReason::kLinkDead);
  EXPECT_NE(r.message.find("link_dead"), std::string::npos) << r.message;
  EXPECT_EQ(r.driver.fault, DriverFault::kLinkDead);
}

TEST_F(RigLoopTest, TooLongSinceTheLastCommandTripsTheWatchdog) {
  controller_.script = [this](int k, control::Command&) {
    if (k == 3) clock_.advance(0.15);
  };
  EXPECT_EQ(run(20).reason, StopReason::kWatchdog);
  expectStoppedAt(3, StopReason::kWatchdog);
  EXPECT_EQ(driver_.sends, 3);
}

TEST_F(RigLoopTest, AnOverrunIsCountedAndPassedDeadlinesAreSkippedNotCaughtUp) {
  controller_.script = [this](int k, control::Command&) {
    if (k == 2) clock_.advance(0.05);  // cycle 2 ends at 0.09 s, past cycle 3 and 4's deadlines
  };
  const RigLoopResult r = run(10);
  EXPECT_EQ(r.reason, StopReason::kCompleted);
  EXPECT_EQ(r.message, "ran 9 of 10 cycles; 1 deadline passed during overruns");
  EXPECT_EQ(r.overruns, 1);
  EXPECT_EQ(r.skipped_cycles, 1);
  std::vector<long> cycles;
  for (const Row& row : rows_.rows) cycles.push_back(row.cycle);
  EXPECT_EQ(cycles, (std::vector<long>{0, 1, 2, 4, 5, 6, 7, 8, 9}));
  EXPECT_TRUE(rows_.rows[2].overrun);
}

TEST_F(RigLoopTest, AnOverrunInTheLastCyclesSkipsOnlyDeadlinesOfTheSchedule) {
  controller_.script = [this](int k, control::Command&) {
    if (k == 8) clock_.advance(0.07);  // cycle 8 ends at 0.23 s, past the end of the schedule
  };
  const RigLoopResult r = run(10);
  EXPECT_EQ(r.reason, StopReason::kCompleted);
  EXPECT_EQ(r.cycles, 9);
  EXPECT_EQ(r.skipped_cycles, 1);
  EXPECT_EQ(r.cycles + r.skipped_cycles, 10);
}

TEST_F(RigLoopTest, ASignalStopsTheLoopBeforeTheNextSendAndWhileWaiting) {
  {
    const StopSignal stop;
    controller_.script = [](int k, control::Command&) {
      if (k == 3) std::raise(SIGINT);
    };
    const RigLoopResult r = run(20, RigLoopSettings{}, &stop);
    EXPECT_EQ(r.reason, StopReason::kSignal);
    EXPECT_NE(r.message.find("SIGINT"), std::string::npos) << r.message;
    expectStoppedAt(3, StopReason::kSignal);
    EXPECT_EQ(driver_.sends, 3);
  }
  rows_.rows.clear();
  FakeClock clock;
  FakeDriver fresh;
  FakeController calm;
  const StopSignal stop;
  clock.on_wait = [](long k) {
    if (k != 5) return true;
    std::raise(SIGTERM);
    return false;
  };
  estimation::Estimator estimator(rig_, map_);
  RigLoop loop(rig_, RigParts{clock, source_, fresh, nullptr}, estimator, calm);
  EXPECT_EQ(loop.run(20, rows_, &stop).reason, StopReason::kSignal);
  ASSERT_EQ(rows_.rows.size(), 6u);
  EXPECT_EQ(rows_.rows.back().stop, StopReason::kSignal);
  EXPECT_EQ(rows_.rows.back().sent, Currents::Zero());
  EXPECT_EQ(fresh.sends, 5);
  EXPECT_TRUE(fresh.safe());
}

TEST_F(RigLoopTest, AnExceptionIsAStopWithTheCoilsZeroed) {
  source_.throw_at = 4;
  const RigLoopResult r = run(20);
  EXPECT_EQ(r.reason, StopReason::kError);
  EXPECT_EQ(r.message, "the camera caught fire");
  expectStoppedAt(4, StopReason::kError);
}

TEST_F(RigLoopTest, TheEndOfTheCameraIsAStopButNotAFault) {
  source_.end_at = 6;
  const RigLoopResult r = run(20);
  EXPECT_EQ(r.reason, StopReason::kCameraEnded);
  EXPECT_FALSE(r.faulted());
  expectStoppedAt(6, StopReason::kCameraEnded);
}

TEST_F(RigLoopTest, ObservationsReachTheEstimatorTheConfiguredCyclesLate) {
  RigLoopSettings s;
  s.observation_delay_cycles = 2;
  run(8, s);
  ASSERT_EQ(rows_.rows.size(), 8u);
  for (const Row& row : rows_.rows) {
    EXPECT_DOUBLE_EQ(row.seen_t_s, row.t_s);
    EXPECT_DOUBLE_EQ(row.used_t_s, std::max(0.0, row.t_s - 2 * kPeriod)) << row.cycle;
  }
}

}  // namespace
}  // namespace ferro::hardware
