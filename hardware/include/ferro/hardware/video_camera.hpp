#pragma once
// A camera behind cv::VideoCapture (design §7): a recorded video, a device number or a
// capture pipeline. Frames are stamped with the source's own timestamps when it has them;
// otherwise with the host's clock on arrival for a live source and with index / fps for a
// recorded one. Gaps in the timestamps count as dropped frames.
//
// A thread of its own reads (and decodes) the source, so that grab() only waits for a frame
// that has not been taken yet: a live source is read continuously and grab() gets the newest
// frame, the ones it replaced counting as dropped; a recording is read one frame ahead, every
// frame in turn (or, with recording_in_real_time, like a live source at its timestamps). Three image buffers rotate
// between the thread and the caller: no allocation once they have the source's size.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/videoio.hpp>

#include "ferro/hardware/camera.hpp"
#include "ferro/hardware/frame_drops.hpp"

namespace ferro::hardware {

struct VideoCameraSettings {
  FrameDropSettings drops;
  /// Frames a live source may queue in its driver. One: the loop wants the newest frame, not
  /// a backlog (a hint; not every backend honours it).
  int live_buffer_frames = 1;
  /// A source that delivers no frame for this long has stopped [s]: over ten periods of the
  /// paper's 50 fps camera, longer than any decode.
  double frame_timeout_s = 0.25;
  /// Play a recording the way a camera delivers frames: from the first grab on, each frame is
  /// due at its timestamp, and a frame not taken by the time the next one is due is replaced
  /// by it (and counted as dropped). A consumer that falls behind a recording then loses
  /// frames, as with a live camera, instead of lagging further behind with every deadline it
  /// misses. Off: every frame in turn, as fast as they are taken (`ferro track`).
  bool recording_in_real_time = false;
  /// A recording's reader decodes under the normal policy at this nice value, even when the
  /// loop (whose priority it inherits) runs under SCHED_FIFO: decoding a lossless frame holds a
  /// CPU for 10-15 ms, and at a real-time priority it kept the kernel's tty work (the serial
  /// link's replies) off that CPU past the link's reply timeout (docs/console.md). -20 weighs
  /// it 87 times a normal program: at -10 (9 times) three browsers starved it of frames. A live
  /// source's reader, which mostly waits for the device, keeps the loop's priority.
  int recording_reader_nice = -20;
  /// What a V4L2 device is asked for when its source names nothing else (the rig camera's
  /// size and rate); 0 leaves the driver's own setting.
  cv::Size device_size;
  double device_fps = 0.0;
};

/// A V4L2 device source: "N" or "N:key=value,..." with the keys width, height (px), fps and
/// exposure (the driver's units, V4L2's exposure_time_absolute: 100 µs steps on UVC cameras;
/// giving it turns auto exposure off). 0 or absent leaves a setting to the driver.
struct DeviceSource {
  int device = 0;
  int width_px = 0;
  int height_px = 0;
  double fps = 0.0;
  double exposure = 0.0;
};

/// Whether `source` names a device ("N" or "N:..."), and if so what it asks. Throws
/// std::invalid_argument naming a key that is unknown or a value that is not a positive number.
bool parseDeviceSource(const std::string& source, DeviceSource& device);

/// Keeps OpenCV's, FFmpeg's and GStreamer's own warnings off stderr, so that Ferro's message
/// about a source is the one seen (the frames decoded are counted and reported instead). Call
/// before the first capture; variables the user has set are left alone, for debugging.
void quietVideoLibraries();

class VideoCamera final : public Camera {
 public:
  /// `source` of one to four digits opens that V4L2 device (with its settings: DeviceSource;
  /// a size the device does not deliver is refused); a GStreamer pipeline (with '!')
  /// goes to GStreamer, a URL (with "://") to whichever backend of OpenCV's takes it, anything
  /// else is a file for FFmpeg. `fps` is the rate the source runs at. Throws
  /// InputError when the source cannot be opened, std::invalid_argument when the settings
  /// cannot work.
  VideoCamera(const std::string& source, double fps, const VideoCameraSettings& settings = VideoCameraSettings{});
  ~VideoCamera() override;
  VideoCamera(const VideoCamera&) = delete;
  VideoCamera& operator=(const VideoCamera&) = delete;

  /// The next frame not taken yet; false at the end of a recording, or when the source has
  /// delivered nothing for frame_timeout_s.
  bool grab(Frame& frame) override;

  /// A device or pipeline rather than a recording: it has no frame count.
  bool live() const { return live_; }
  /// The frame size the source announces; empty when it does not say.
  cv::Size announcedSize() const { return announced_size_; }
  /// The frames a recording's container announces; 0 for a live source or one that does not say.
  std::int64_t announcedFrameCount() const { return announced_frames_; }
  /// Frames lost so far, by the source or replaced before they were taken.
  std::int64_t droppedFrames() const;

 private:
  void readFrames();
  /// The frame's time from the source, the host clock or its index.
  double stamp(std::int64_t index);
  /// Waits until the reader should read the next frame; false when stopping.
  bool waitToRead();

  VideoCameraSettings settings_;
  cv::VideoCapture capture_;
  double fps_;
  bool live_ = false;
  cv::Size announced_size_;
  std::int64_t announced_frames_ = 0;
  FrameDropDetector drops_;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  /// The frame being read, the frame ready to be taken, and its details.
  cv::Mat reading_;
  cv::Mat ready_;
  bool has_ready_ = false;
  double ready_t_s_ = 0.0;
  std::int64_t ready_index_ = -1;
  /// Frames lost since the last one taken, and in all.
  std::int64_t lost_since_taken_ = 0;
  std::int64_t lost_ = 0;
  bool ended_ = false;
  bool stopping_ = false;
  /// Playing a recording in real time: the steady clock minus the recording's clock, from
  /// the first frame taken.
  bool playing_ = false;
  double play_offset_s_ = 0.0;
  std::thread reader_;
};

}  // namespace ferro::hardware
