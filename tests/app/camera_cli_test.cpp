// The camera in the loop from the command line: `ferro sim` with and without images, its
// videos, and `ferro track` reading a recorded run back to the same tracks.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ferro/hardware/video_recorder.hpp"

namespace ferro::app {
namespace {

using testing::contains;

using testing::runFerro;

std::string readAll(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST(CameraCliTest, SimRunsWithTheCameraByDefaultAndWithoutIt) {
  const auto dir = testing::freshDir("camera_cli_modes");
  const std::string scenario = testing::writeShortCircle(dir, "camera-cli", 2.0);
  const auto with = runFerro("sim " + scenario + " --out " + (dir / "with").string());
  ASSERT_EQ(with.exit_code, 0) << with.output;
  const std::string tracks = readAll(dir / "with" / "tracks.csv");
  EXPECT_EQ(
      tracks.rfind("frame,t_s,droplet_x_mm,droplet_y_mm,droplet_angle_deg,droplet_sigma,ball_x_mm,ball_y_mm,lost\n", 0),
      0u);
  EXPECT_EQ(lines(tracks), 101);
  const nlohmann::json summary = nlohmann::json::parse(readAll(dir / "with" / "summary.json"));
  EXPECT_EQ(summary["tracker_lost_cycles"], 0);
  EXPECT_LT(summary["droplet_error_mm"]["rms"].get<double>(), 1.0);

  const auto without = runFerro("sim " + scenario + " --no-camera --out " + (dir / "without").string());
  ASSERT_EQ(without.exit_code, 0) << without.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "without" / "log.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "without" / "tracks.csv"));
}

TEST(CameraCliTest, ARecordedRunIsTrackedAgainToTheSameTracks) {
  const auto dir = testing::freshDir("camera_cli_video");
  const std::string scenario = testing::writeShortCircle(dir, "camera-cli", 0.5);
  const std::string video = (dir / "frames.avi").string();
  const std::string overlay = (dir / "overlay.mkv").string();
  const auto sim =
      runFerro("sim " + scenario + " --out " + (dir / "run").string() + " --video " + video + " --overlay " + overlay);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  EXPECT_GT(std::filesystem::file_size(overlay), 0u);
  const std::string tracks = (dir / "again.csv").string();
  const auto track = runFerro("track " + video + " --out " + tracks);
  ASSERT_EQ(track.exit_code, 0) << track.output;
  EXPECT_TRUE(contains(track.output, "25 frames")) << track.output;
  EXPECT_EQ(readAll(tracks), readAll(dir / "run" / "tracks.csv"));
}

TEST(CameraCliTest, ASnapshotIsTheFrameTakenAtItsTimeAsAPng) {
  const auto dir = testing::freshDir("camera_cli_snapshot");
  const std::string scenario = testing::writeShortCircle(dir, "camera-cli", 0.5);
  const std::string png = (dir / "at-0.2.png").string();
  const auto sim = runFerro("sim " + scenario + " --out " + (dir / "run").string() + " --snapshot 0.2:" + png);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string bytes = readAll(png);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(bytes.size(), 10000u);  // a 512 x 384 frame, not a blank
  for (const std::string& bad :
       {"0.2:" + (dir / "x.jpg").string(), std::string("later:") + png, std::string("-1:") + png, std::string("0.2")}) {
    const auto r = runFerro("sim " + scenario + " --out " + (dir / "bad").string() + " --snapshot " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "snapshot")) << r.output;
  }
  const auto blind = runFerro("sim " + scenario + " --no-camera --out " + (dir / "blind").string() +
                              " --snapshot 0.1:" + (dir / "b.png").string());
  EXPECT_EQ(blind.exit_code, 2) << blind.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "blind" / "log.csv"));
}

TEST(CameraCliTest, AnOverlaySnapshotIsTheSameFrameAnnotated) {
  const auto dir = testing::freshDir("camera_cli_overlay_snapshot");
  const std::string scenario = testing::writeShortCircle(dir, "camera-cli", 0.5);
  const std::string raw = (dir / "raw.png").string(), annotated = (dir / "annotated.png").string();
  const auto sim = runFerro("sim " + scenario + " --out " + (dir / "run").string() + " --snapshot 0.2:" + raw +
                            " --overlay-snapshot 0.2:" + annotated);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const cv::Mat a = cv::imread(raw), b = cv::imread(annotated);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  cv::Mat differs;
  cv::compare(a, b, differs, cv::CMP_NE);
  const double changed = static_cast<double>(cv::countNonZero(differs.reshape(1))) / static_cast<double>(a.total() * 3);
  // The drawing (the ellipse, the path, the scale bar, the coils) covers part of the frame, not all.
  EXPECT_GT(changed, 0.005);
  EXPECT_LT(changed, 0.5);
  const auto bad = runFerro("sim " + scenario + " --out " + (dir / "bad").string() +
                            " --overlay-snapshot 0.2:" + (dir / "x.jpg").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "--overlay-snapshot")) << bad.output;
  const auto twice = runFerro("sim " + scenario + " --out " + (dir / "twice").string() + " --snapshot 0.2:" + raw +
                              " --overlay-snapshot 0.3:" + raw);
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "twice" / "log.csv"));
}

TEST(CameraCliTest, BadVideoOptionsExitTwoBeforeWritingAnything) {
  const auto dir = testing::freshDir("camera_cli_bad");
  const std::string scenario = testing::writeShortCircle(dir, "camera-cli", 0.2);
  const auto mp4 =
      runFerro("sim " + scenario + " --out " + (dir / "a").string() + " --video " + (dir / "x.mp4").string());
  EXPECT_EQ(mp4.exit_code, 2);
  EXPECT_TRUE(contains(mp4.output, "x.mp4")) << mp4.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "a" / "log.csv"));
  const auto blind = runFerro("sim " + scenario + " --no-camera --out " + (dir / "b").string() + " --overlay " +
                              (dir / "o.avi").string());
  EXPECT_EQ(blind.exit_code, 2);
  EXPECT_TRUE(contains(blind.output, "camera")) << blind.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "b" / "log.csv"));
}

TEST(CameraCliTest, TrackRejectsBadInputWithExitTwo) {
  const auto dir = testing::freshDir("camera_cli_track_bad");
  const std::string out = (dir / "t.csv").string();
  const auto missing = runFerro("track /nonexistent/video.avi --out " + out);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(contains(missing.output, "/nonexistent/video.avi")) << missing.output;
  EXPECT_EQ(runFerro("track " + (dir / "v.avi").string()).exit_code, 2);  // no --out
  {
    hardware::VideoRecorder small((dir / "small.avi").string(), 50.0, cv::Size(64, 48));
    small.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(128)));
  }
  const auto wrong_size = runFerro("track " + (dir / "small.avi").string() + " --out " + out);
  EXPECT_EQ(wrong_size.exit_code, 2);
  EXPECT_TRUE(contains(wrong_size.output, "64x48")) << wrong_size.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  const auto bad_rig = runFerro("track " + (dir / "small.avi").string() + " --out " + out + " --rig nowhere.yaml");
  EXPECT_EQ(bad_rig.exit_code, 2);
  EXPECT_TRUE(contains(bad_rig.output, "nowhere.yaml")) << bad_rig.output;
}

TEST(CameraCliTest, HelpNamesTheCameraOptions) {
  const auto sim = runFerro("sim --help");
  for (const char* option : {"--no-camera", "--video", "--overlay"})
    EXPECT_TRUE(contains(sim.output, option)) << option;
  const auto track = runFerro("track --help");
  EXPECT_EQ(track.exit_code, 0);
  EXPECT_TRUE(contains(track.output, "--out")) << track.output;
  EXPECT_TRUE(contains(track.output, "--rig")) << track.output;
}

}  // namespace
}  // namespace ferro::app
