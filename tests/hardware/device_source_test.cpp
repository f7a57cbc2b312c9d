// The camera source's device settings: `--camera N:width=W,height=H,fps=F,exposure=E`.

#include <gtest/gtest.h>

#include "ferro/hardware/video_camera.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::hardware {
namespace {

TEST(DeviceSourceTest, ADeviceNumberWithItsSettings) {
  DeviceSource d;
  ASSERT_TRUE(parseDeviceSource("2", d));
  EXPECT_EQ(d.device, 2);
  EXPECT_EQ(d.width_px, 0);
  EXPECT_EQ(d.fps, 0.0);
  ASSERT_TRUE(parseDeviceSource("0:width=1280,height=720,fps=60,exposure=150", d));
  EXPECT_EQ(d.device, 0);
  EXPECT_EQ(d.width_px, 1280);
  EXPECT_EQ(d.height_px, 720);
  EXPECT_EQ(d.fps, 60.0);
  EXPECT_EQ(d.exposure, 150.0);
}

TEST(DeviceSourceTest, FilesPipelinesAndUrlsAreNotDevices) {
  DeviceSource d;
  EXPECT_FALSE(parseDeviceSource("run.avi", d));
  EXPECT_FALSE(parseDeviceSource("videotestsrc ! appsink", d));
  EXPECT_FALSE(parseDeviceSource("rtsp://camera/stream", d));
  EXPECT_FALSE(parseDeviceSource("123456", d));
}

TEST(DeviceSourceTest, BadSettingsAreRefusedByName) {
  DeviceSource d;
  for (const char* bad : {"0:width=-640", "0:fps=nan", "0:gain=3", "0:width", "0:exposure=0", "0:width=1e300",
                          "0:height=480.5", "0:width=8", "0:fps=1e9", "0:exposure=1e12"}) {
    try {
      parseDeviceSource(bad, d);
      FAIL() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ferro::hardware
