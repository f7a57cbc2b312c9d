// The loop's thread at a real-time priority: granted where the system permits it (this test
// runs as root in CI and on the VM), refused with a reason otherwise, inherited by the threads
// it starts, and given up by a thread that asks for normal scheduling; a recording's reader,
// started by a real-time loop, decodes under the normal policy at its nice value.

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/hardware/thread_priority.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/hardware/video_recorder.hpp"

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

TEST(ThreadPriority, AThreadGivingUpFifoTakesTheNiceValueItAsksFor) {
  std::thread([] {
    if (!runAtRealtimePriority(10).realtime) GTEST_SKIP() << "real-time scheduling not permitted";
    int policy = -1, nice = 0;
    std::thread([&] {
      runAtNormalPriority(-20);
      policy = policyOfThisThread();
      nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
    }).join();
    EXPECT_EQ(policy, SCHED_OTHER);
    EXPECT_EQ(nice, -20);
    EXPECT_EQ(::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())), 0);  // the caller's stays
  }).join();
}

/// Each thread of this process: its policy (field 41 of /proc/self/task/TID/stat) and nice (19).
std::vector<std::pair<int, int>> policiesAndNices() {
  std::vector<std::pair<int, int>> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream in(task.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // The command name may hold spaces: fields are counted after its closing parenthesis.
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));
    std::vector<std::string> f{std::istream_iterator<std::string>(fields), std::istream_iterator<std::string>()};
    if (f.size() > 38) out.emplace_back(std::stoi(f[38]), std::stoi(f[16]));
  }
  return out;
}

TEST(ThreadPriority, ARecordingsReaderStartedByAFifoLoopDecodesUnderTheNormalPolicyAtItsNice) {
  const std::string path = (std::filesystem::temp_directory_path() / "ferro_test_reader_priority.mkv").string();
  const cv::Size size(64, 48);
  {
    VideoRecorder recorder(path, 50.0, size);
    for (int i = 0; i < 3; ++i) recorder.write(cv::Mat(size, CV_8UC3, cv::Scalar::all(40 * i)));
  }
  VideoCameraSettings beyond;
  beyond.recording_reader_nice = 20;
  EXPECT_THROW(VideoCamera(path, 50.0, beyond), std::invalid_argument);
  std::thread([&] {
    if (!runAtRealtimePriority(10).realtime) GTEST_SKIP() << "real-time scheduling not permitted";
    VideoCameraSettings settings;
    VideoCamera camera(path, 50.0, settings);
    Frame frame;
    ASSERT_TRUE(camera.grab(frame));  // the reader has started and lowered itself
    int readers = 0;
    for (const auto& [policy, nice] : policiesAndNices())
      readers += policy == SCHED_OTHER && nice == settings.recording_reader_nice;
    EXPECT_EQ(readers, 1);
  }).join();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ferro::hardware
