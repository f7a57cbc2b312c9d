// The loop's thread at a real-time priority: granted where the system permits it (this test
// runs as root in CI and on the VM), refused with a reason otherwise, inherited by the threads
// it starts, and given up by a thread that asks for normal scheduling.

#include <pthread.h>
#include <sched.h>

#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "ferro/hardware/thread_priority.hpp"

namespace ferro::hardware {
namespace {

int policyOfThisThread() {
  int policy = -1;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  return policy;
}

TEST(ThreadPriority, ZeroMeansNormalSchedulingAndOutOfRangeIsRefused) {
  std::thread([] {
    const ThreadScheduling s = runAtRealtimePriority(0);
    EXPECT_FALSE(s.realtime);
    EXPECT_TRUE(s.problem.empty());
    EXPECT_EQ(s.describe(), "SCHED_OTHER");
    EXPECT_EQ(policyOfThisThread(), SCHED_OTHER);
  }).join();
  EXPECT_THROW(runAtRealtimePriority(-1), std::invalid_argument);
  EXPECT_THROW(runAtRealtimePriority(kMaxRealtimePriority + 1), std::invalid_argument);
}

TEST(ThreadPriority, GrantedTheThreadRunsUnderFifoItsChildrenInheritItAndCanGiveItUp) {
  std::thread([] {
    const ThreadScheduling s = runAtRealtimePriority(10);
    if (!s.realtime) {
      // Not permitted here: the thread keeps its policy, and the reason is given.
      EXPECT_NE(s.problem.find("SCHED_FIFO 10 refused"), std::string::npos) << s.problem;
      EXPECT_EQ(policyOfThisThread(), SCHED_OTHER);
      GTEST_SKIP() << "real-time scheduling not permitted: " << s.problem;
    }
    EXPECT_EQ(s.describe(), "SCHED_FIFO 10");
    EXPECT_EQ(policyOfThisThread(), SCHED_FIFO);
    int child_policy = -1, lowered_policy = -1;
    std::thread([&] {
      child_policy = policyOfThisThread();
      runAtNormalPriority();
      lowered_policy = policyOfThisThread();
    }).join();
    EXPECT_EQ(child_policy, SCHED_FIFO);
    EXPECT_EQ(lowered_policy, SCHED_OTHER);
    EXPECT_EQ(policyOfThisThread(), SCHED_FIFO);  // the child's choice is its own
  }).join();
}

}  // namespace
}  // namespace ferro::hardware
