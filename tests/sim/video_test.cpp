// Lossless recording and reading back: the frames and their timestamps survive exactly.

#include <filesystem>

#include <gtest/gtest.h>

#include "ferro/sim/sim_camera.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/hardware/video_recorder.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::sim {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ferro_test_" + name)).string();
}

TEST(VideoTest, RecordedFramesReadBackBitForBitWithTheirTimes) {
  const Rig rig = loadRig("paper");
  SimCamera camera(rig);
  const std::string path = tempPath("video_roundtrip.mkv");
  std::vector<cv::Mat> frames(5);
  {
    hardware::VideoRecorder recorder(path, rig.camera.fps, cv::Size(rig.camera.width_px, rig.camera.height_px));
    PlantState s;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      s.droplet_position = Vec2(1e-4 * static_cast<double>(i), 0.0);
      camera.render(s, frames[i]);
      recorder.write(frames[i]);
    }
  }
  hardware::VideoCamera video(path, rig.camera.fps);
  hardware::Frame frame;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_TRUE(video.grab(frame)) << i;
    EXPECT_EQ(cv::norm(frame.image, frames[i], cv::NORM_INF), 0.0) << i;
    EXPECT_NEAR(frame.t_s, 0.02 * static_cast<double>(i), 1e-9);
    EXPECT_EQ(frame.index, static_cast<std::int64_t>(i));
  }
  EXPECT_FALSE(video.grab(frame));
}

TEST(VideoTest, BadPathsAndSourcesAreRejected) {
  EXPECT_THROW(hardware::VideoRecorder::checkPath("frames.mp4"), InputError);
  EXPECT_NO_THROW(hardware::VideoRecorder::checkPath("frames.avi"));
  EXPECT_THROW(hardware::VideoRecorder("/nonexistent/dir/x.avi", 50.0, cv::Size(64, 48)), InputError);
  EXPECT_THROW(hardware::VideoCamera("/nonexistent/video.avi", 50.0), InputError);
}

}  // namespace
}  // namespace ferro::sim
