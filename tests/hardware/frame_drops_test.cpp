// Dropped frames are found from gaps in the frame timestamps: by FrameDropDetector on its own,
// and by VideoCamera on a recording whose frames are further apart than the rate it is told.

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "ferro/hardware/frame_drops.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/hardware/video_recorder.hpp"

namespace ferro::hardware {
namespace {

constexpr double kFps = 50.0;
constexpr double kPeriodS = 1.0 / kFps;

TEST(FrameDropTest, JitterIsNoDropAndEachMissingPeriodIsOne) {
  FrameDropDetector drops(kFps);
  EXPECT_EQ(drops.observe(0.0), 0);
  EXPECT_EQ(drops.observe(1.0 * kPeriodS), 0);
  EXPECT_EQ(drops.observe(2.4 * kPeriodS), 0);  // 1.4 periods late: jitter
  EXPECT_EQ(drops.observe(3.0 * kPeriodS), 0);  // and early again
  EXPECT_EQ(drops.observe(5.0 * kPeriodS), 1);  // frame 4 is missing
  EXPECT_EQ(drops.observe(9.1 * kPeriodS), 3);  // frames 6, 7, 8
  EXPECT_EQ(drops.observe(10.0 * kPeriodS), 0);
  EXPECT_EQ(drops.dropped(), 4);
}

TEST(FrameDropTest, SettingsThatCannotTellJitterFromADropAreRejected) {
  EXPECT_THROW(FrameDropDetector(0.0), std::invalid_argument);
  FrameDropSettings s;
  s.gap_periods = 1.0;
  EXPECT_THROW(FrameDropDetector(kFps, s), std::invalid_argument);
  s.gap_periods = 2.5;
  EXPECT_THROW(FrameDropDetector(kFps, s), std::invalid_argument);
}

TEST(FrameDropTest, AVideoCameraCountsTheFramesMissingFromItsTimestamps) {
  // Recorded at a third of the rate the camera is said to run at: every frame is three periods
  // after the one before, so two were lost before each but the first.
  const std::string path = (std::filesystem::temp_directory_path() / "ferro_test_frame_drops.mkv").string();
  const cv::Size size(64, 48);
  constexpr int kFrames = 6;
  {
    VideoRecorder recorder(path, kFps / 3.0, size);
    for (int i = 0; i < kFrames; ++i) recorder.write(cv::Mat(size, CV_8UC3, cv::Scalar::all(20 * i)));
  }
  VideoCamera camera(path, kFps);
  EXPECT_FALSE(camera.live());
  EXPECT_EQ(camera.announcedSize(), size);
  Frame frame;
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_TRUE(camera.grab(frame)) << i;
    EXPECT_EQ(frame.index, i);
    EXPECT_NEAR(frame.t_s, 3.0 * kPeriodS * i, 1e-3) << i;
    EXPECT_EQ(frame.dropped_before, i == 0 ? 0 : 2) << i;
  }
  EXPECT_FALSE(camera.grab(frame));
  EXPECT_EQ(camera.droppedFrames(), 2 * (kFrames - 1));
}

TEST(FrameDropTest, ARecordingPlayedInRealTimeSkipsTheFramesALateConsumerMissed) {
  const std::string path = (std::filesystem::temp_directory_path() / "ferro_test_real_time.mkv").string();
  const cv::Size size(64, 48);
  constexpr int kFrames = 40;
  {
    VideoRecorder recorder(path, kFps, size);
    for (int i = 0; i < kFrames; ++i) recorder.write(cv::Mat(size, CV_8UC3, cv::Scalar::all(5 * i)));
  }
  VideoCameraSettings settings;
  settings.recording_in_real_time = true;
  VideoCamera camera(path, kFps, settings);
  Frame frame;
  ASSERT_TRUE(camera.grab(frame));
  const auto start = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // 15 periods
  ASSERT_TRUE(camera.grab(frame));
  const double late_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // The frame handed out is at most a period overdue, and the ones before it count as dropped.
  EXPECT_GE(frame.t_s + kPeriodS, late_s - 5e-3) << frame.index;
  EXPECT_GE(frame.index, 14);
  EXPECT_EQ(frame.dropped_before, frame.index - 1);
  EXPECT_EQ(camera.droppedFrames(), frame.index - 1);
  // Taken in time, the next frame follows without a gap.
  const std::int64_t index = frame.index;
  ASSERT_TRUE(camera.grab(frame));
  EXPECT_LE(frame.index, index + 2);
}

}  // namespace
}  // namespace ferro::hardware
