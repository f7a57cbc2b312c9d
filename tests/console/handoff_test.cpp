// The loop's side of the console: the snapshot handoff never blocks and never tears a value,
// the command queue is bounded, and a task switch happens between cycles without allocating.

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/console/bounded_queue.hpp"
#include "ferro/console/frame_ring.hpp"
#include "ferro/console/live_snapshot.hpp"
#include "ferro/console/task_switch.hpp"
#include "ferro/console/triple_buffer.hpp"
#include "support/allocation_counter.hpp"

namespace ferro::console {
namespace {

struct Stamp {
  std::vector<long> values = std::vector<long>(64, -1);
};

TEST(TripleBufferTest, TheReaderGetsTheNewestValueOnceAndOlderOnesAreOverwritten) {
  TripleBuffer<int> buffer(0);
  EXPECT_FALSE(buffer.fetch());
  buffer.back() = 1;
  buffer.publish();
  buffer.back() = 2;
  buffer.publish();
  ASSERT_TRUE(buffer.fetch());
  EXPECT_EQ(buffer.front(), 2);
  EXPECT_FALSE(buffer.fetch());  // nothing new
  EXPECT_EQ(buffer.front(), 2);
  buffer.back() = 3;
  buffer.publish();
  ASSERT_TRUE(buffer.fetch());
  EXPECT_EQ(buffer.front(), 3);
}

TEST(TripleBufferTest, AReaderOnAnotherThreadNeverSeesAHalfWrittenValueNorAnOlderOne) {
  TripleBuffer<Stamp> buffer(Stamp{});
  constexpr long kWrites = 200000;
  std::atomic<bool> done{false};
  std::atomic<long> seen{0};
  long torn = 0, backwards = 0;
  std::thread reader([&] {
    long last = -1;
    while (!done.load()) {
      if (!buffer.fetch()) continue;
      const Stamp& s = buffer.front();
      for (long v : s.values) torn += v != s.values[0] ? 1 : 0;
      backwards += s.values[0] < last ? 1 : 0;
      last = s.values[0];
      ++seen;
    }
  });
  // However the threads are scheduled, the reader gets to read while the writer writes.
  for (long k = 0; k < kWrites || seen.load() < 100; ++k) {
    for (long& v : buffer.back().values) v = k;
    buffer.publish();
  }
  done = true;
  reader.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_GE(seen.load(), 100);
}

TEST(TripleBufferTest, PublishingAllocatesNothing) {
  TripleBuffer<Stamp> buffer(Stamp{});
  test_support::startCountingAllocations();
  for (int k = 0; k < 100; ++k) {
    buffer.back().values[0] = k;
    buffer.publish();
  }
  EXPECT_EQ(test_support::stopCountingAllocations(), 0);
}

TEST(BoundedQueueTest, PushFailsWhenFullAndValuesComeOutInOrder) {
  BoundedQueue<int, 3> q;
  int a = 1, b = 2, c = 3, d = 4;
  EXPECT_TRUE(q.push(std::move(a)));
  EXPECT_TRUE(q.push(std::move(b)));
  EXPECT_TRUE(q.tryPush(std::move(c)));
  EXPECT_FALSE(q.push(std::move(d)));
  EXPECT_FALSE(q.tryPush(std::move(d)));
  EXPECT_EQ(q.size(), 3u);
  int out = 0;
  ASSERT_TRUE(q.tryPop(out));
  EXPECT_EQ(out, 1);
  ASSERT_TRUE(q.pop(out));
  EXPECT_EQ(out, 2);
  ASSERT_TRUE(q.tryPop(out));
  EXPECT_EQ(out, 3);
  EXPECT_FALSE(q.tryPop(out));
}

/// Commands a constant current and counts its steps.
class Constant final : public control::Controller {
 public:
  explicit Constant(double a) {
    command_.currents.setConstant(a);
    taken_out.reserve(kNumCoils);  // the fake's own bookkeeping allocates nothing in a step
  }
  const control::Command& step(const Estimate&, double) override {
    ++steps;
    return command_;
  }
  void reset() override {}
  std::string name() const override { return "constant"; }
  void takeOutCoil(int coil) override { taken_out.push_back(coil); }
  int steps = 0;
  std::vector<int> taken_out;

 private:
  control::Command command_;
};

TEST(TaskSwitchTest, APreparedTaskTakesOverAtTheNextStepAndTheOldControllerGoesBack) {
  TaskInbox inbox;
  ControllerOutbox outbox;
  auto first = std::make_unique<Constant>(0.1);
  Constant* first_raw = first.get();
  TaskSwitch tasks(std::move(first), inbox, outbox);
  EXPECT_EQ(tasks.name(), "constant");
  const Estimate e;
  EXPECT_DOUBLE_EQ(tasks.step(e, 0.0).currents[0], 0.1);
  tasks.takeOutCoil(2);
  EXPECT_EQ(first_raw->taken_out, std::vector<int>{2});

  auto second = std::make_unique<Constant>(0.7);
  Constant* second_raw = second.get();
  ASSERT_TRUE(inbox.push(PreparedTask{5, std::move(second)}));
  EXPECT_EQ(tasks.taskId(), 0);  // nothing changes until the loop steps
  test_support::startCountingAllocations();
  const double sent = tasks.step(e, 0.02).currents[0];
  const long allocations = test_support::stopCountingAllocations();
  EXPECT_DOUBLE_EQ(sent, 0.7);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(tasks.taskId(), 5);
  // The coil found dead before is out of the new controller too.
  EXPECT_EQ(second_raw->taken_out, std::vector<int>{2});
  std::unique_ptr<control::Controller> returned;
  ASSERT_TRUE(outbox.pop(returned));
  EXPECT_EQ(returned.get(), first_raw);
  EXPECT_EQ(first_raw->steps, 1);
}

TEST(TaskSwitchTest, WithTheOutboxFullTheOldControllerIsKeptUntilThereIsRoom) {
  TaskInbox inbox;
  ControllerOutbox outbox;
  for (std::size_t i = 0; i < ControllerOutbox::capacity(); ++i) {
    std::unique_ptr<control::Controller> filler = std::make_unique<Constant>(0.0);
    ASSERT_TRUE(outbox.push(std::move(filler)));
  }
  TaskSwitch tasks(std::make_unique<Constant>(0.1), inbox, outbox);
  ASSERT_TRUE(inbox.push(PreparedTask{1, std::make_unique<Constant>(0.2)}));
  ASSERT_TRUE(inbox.push(PreparedTask{2, std::make_unique<Constant>(0.3)}));
  const Estimate e;
  EXPECT_DOUBLE_EQ(tasks.step(e, 0.0).currents[0], 0.2);   // switched; the old one waits
  EXPECT_DOUBLE_EQ(tasks.step(e, 0.02).currents[0], 0.2);  // no room: task 2 waits too
  std::unique_ptr<control::Controller> out;
  ASSERT_TRUE(outbox.pop(out));
  // Room for one: the waiting controller goes back, and task 2 takes over.
  EXPECT_DOUBLE_EQ(tasks.step(e, 0.04).currents[0], 0.3);
  EXPECT_EQ(tasks.taskId(), 2);
  EXPECT_EQ(outbox.size(), ControllerOutbox::capacity());
}

TEST(LiveSnapshotTest, TheCycleIsCopiedWithBothPlansThePhaseAndTheDeadCoilsWithoutAllocating) {
  const estimation::Observation seen;
  const Estimate estimate;
  control::Command command;
  command.predicted = {Vec2(1e-3, 0.0), Vec2(1.2e-3, 0.1e-3)};
  command.predicted_ball = {Vec2(2e-3, 0.0), Vec2(2.05e-3, 0.0), Vec2(2.1e-3, 0.01e-3)};
  command.phase = control::TaskPhase::kPush;
  hardware::CycleReport report{7,
                               0.14,
                               nullptr,
                               nullptr,
                               seen,
                               seen,
                               estimate,
                               command,
                               Currents::Zero(),
                               hardware::StageTimes{},
                               false,
                               hardware::StopReason::kNone};
  report.coil_dead[3] = true;
  LiveSnapshot out = sizedSnapshot(8, 8);
  test_support::startCountingAllocations();
  fillSnapshot(report, hardware::DriverStatus{}, 2, out);
  EXPECT_EQ(test_support::stopCountingAllocations(), 0);
  EXPECT_EQ(out.cycle, 7);
  ASSERT_EQ(out.planned_count, 2);
  EXPECT_EQ(out.planned[1], command.predicted[1]);
  ASSERT_EQ(out.planned_ball_count, 3);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(out.planned_ball[static_cast<size_t>(k)], command.predicted_ball[static_cast<size_t>(k)]);
  EXPECT_EQ(out.phase, control::TaskPhase::kPush);
  EXPECT_EQ(out.coil_dead, (std::array<bool, kNumCoils>{false, false, false, true, false}));
  EXPECT_EQ(out.task_id, 2);
}

TEST(FrameRingTest, KeepsEveryFrameWhileThereIsRoomAndCountsTheOnesDropped) {
  FrameRing ring(2, 8, 6);
  EXPECT_EQ(ring.slotToFill(), nullptr);  // not recording
  ring.setEnabled(true);
  for (long k = 0; k < 3; ++k) {
    LiveSnapshot* slot = ring.slotToFill();
    if (k < 2) {
      ASSERT_NE(slot, nullptr);
      slot->cycle = k;
      ring.commit();
    } else {
      EXPECT_EQ(slot, nullptr);
    }
  }
  EXPECT_EQ(ring.dropped(), 1);
  ASSERT_NE(ring.oldest(), nullptr);
  EXPECT_EQ(ring.oldest()->cycle, 0);
  ring.release();
  EXPECT_EQ(ring.oldest()->cycle, 1);
  ring.release();
  EXPECT_EQ(ring.oldest(), nullptr);
}

}  // namespace
}  // namespace ferro::console
