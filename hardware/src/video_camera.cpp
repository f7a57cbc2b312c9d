#include "ferro/hardware/video_camera.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <cstdlib>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <opencv2/core/utils/logger.hpp>
#include <pthread.h>
#include <signal.h>

#include "ferro/hardware/thread_priority.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::hardware {
namespace {

double steadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A device number has a few digits; a longer run of digits is a file's name.
constexpr std::size_t kMaxDeviceDigits = 4;

/// The one backend that can open `source`, so that OpenCV does not probe every other one (its
/// gphoto2 backend scans USB on each failed probe, and keeps what libusb gave it): a local
/// file is FFmpeg's (Ferro records FFV1), a pipeline GStreamer's; only what is neither (a URL,
/// say) goes through OpenCV's probing. A missing file fails at once with Ferro's message.
cv::VideoCaptureAPIs backendFor(const std::string& source) {
  if (source.find('!') != std::string::npos) return cv::CAP_GSTREAMER;
  if (source.find("://") != std::string::npos) return cv::CAP_ANY;
  return cv::CAP_FFMPEG;
}

/// Exposure in the driver's units (UVC: 100 µs steps), at most 100 s.
constexpr double kMaxExposure = 1e6;

/// A finite number in (0, hi] — a whole one when `whole` — or InputError naming the setting.
double settingValue(const std::string& source, const std::string& key, const std::string& text, double hi, bool whole) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || !(value > 0.0) || value > hi ||
      (whole && value != std::floor(value))) {
    throw InputError(fmt::format("{}: device setting '{}': expected {} in (0, {:g}], got '{}'", source, key,
                                 whole ? "a whole number" : "a number", hi, text.substr(0, 40)));
  }
  return value;
}

/// A frame side [px]: a whole number within the rig file's bounds.
int sideValue(const std::string& source, const std::string& key, const std::string& text) {
  const double value = settingValue(source, key, text, bounds::kMaxCameraSidePx, true);
  if (value < bounds::kMinCameraSidePx) {
    throw InputError(fmt::format("{}: device setting '{}': expected at least {} px, got '{}'", source, key,
                                 bounds::kMinCameraSidePx, text.substr(0, 40)));
  }
  return static_cast<int>(value);
}

/// Asks the device for what `device` names, then checks the size it delivers.
void configureDevice(cv::VideoCapture& capture, const DeviceSource& device, const std::string& source) {
  if (device.width_px > 0) capture.set(cv::CAP_PROP_FRAME_WIDTH, device.width_px);
  if (device.height_px > 0) capture.set(cv::CAP_PROP_FRAME_HEIGHT, device.height_px);
  if (device.fps > 0.0) capture.set(cv::CAP_PROP_FPS, device.fps);
  if (device.exposure > 0.0) {
    // V4L2's exposure_auto: 1 is manual, as OpenCV's V4L2 backend passes it through.
    capture.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);
    capture.set(cv::CAP_PROP_EXPOSURE, device.exposure);
  }
  const int width = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH));
  const int height = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  if ((device.width_px > 0 && width != device.width_px) || (device.height_px > 0 && height != device.height_px)) {
    throw InputError(
        fmt::format("{}: the device delivers {}x{} frames, not the {}x{} asked for (v4l2-ctl "
                    "--list-formats-ext lists its sizes)",
                    source, width, height, device.width_px, device.height_px));
  }
}

}  // namespace

bool parseDeviceSource(const std::string& source, DeviceSource& device) {
  const std::size_t colon = source.find(':');
  const std::string number = source.substr(0, colon);
  const bool digits = !number.empty() && number.size() <= kMaxDeviceDigits &&
                      std::all_of(number.begin(), number.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
  if (!digits) return false;
  device = DeviceSource{};
  device.device = std::stoi(number);
  if (colon == std::string::npos) return true;
  std::stringstream settings(source.substr(colon + 1));
  for (std::string item; std::getline(settings, item, ',');) {
    const std::size_t equals = item.find('=');
    const std::string key = item.substr(0, equals);
    const std::string value = equals == std::string::npos ? "" : item.substr(equals + 1);
    if (key == "width") {
      device.width_px = sideValue(source, key, value);
    } else if (key == "height") {
      device.height_px = sideValue(source, key, value);
    } else if (key == "fps") {
      device.fps = settingValue(source, key, value, bounds::kMaxCameraFps, false);
    } else if (key == "exposure") {
      device.exposure = settingValue(source, key, value, kMaxExposure, false);
    } else {
      throw InputError(source + ": unknown device setting '" + key.substr(0, 40) +
                       "' (expected width, height, fps or exposure, as N:width=W,height=H,fps=F,exposure=E)");
    }
  }
  return true;
}

/// The nice values Linux offers.
constexpr int kMinNice = -20;
constexpr int kMaxNice = 19;

void quietVideoLibraries() {
  constexpr int kNoOverwrite = 0;
  if (std::getenv("OPENCV_LOG_LEVEL") == nullptr) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  // FFmpeg's AV_LOG_QUIET; OpenCV's FFmpeg backend reads this when it first loads.
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", kNoOverwrite);
  ::setenv("GST_DEBUG", "0", kNoOverwrite);
}

VideoCamera::VideoCamera(const std::string& source, double fps, const VideoCameraSettings& settings)
    : settings_(settings), fps_(fps), drops_(fps, settings.drops) {
  if (!(settings.frame_timeout_s > 0.0) || !(settings.live_buffer_frames >= 1) ||
      settings.recording_reader_nice < kMinNice || settings.recording_reader_nice > kMaxNice) {
    throw std::invalid_argument(
        "VideoCameraSettings: frame_timeout_s must be positive, live_buffer_frames >= 1, recording_reader_nice in "
        "[-20, 19]");
  }
  DeviceSource request;
  const bool device = parseDeviceSource(source, request);
  const bool opened = device ? capture_.open(request.device, cv::CAP_V4L2) : capture_.open(source, backendFor(source));
  if (!opened || !capture_.isOpened()) {
    throw InputError(source + ": cannot open this video source");
  }
  if (device) {
    if (request.width_px == 0) request.width_px = settings.device_size.width;
    if (request.height_px == 0) request.height_px = settings.device_size.height;
    if (request.fps == 0.0) request.fps = settings.device_fps;
    configureDevice(capture_, request, source);
  }
  // Asked here, once: the reader thread owns the capture from now on.
  const double frame_count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
  live_ = !(frame_count > 0.0);
  if (!live_ && std::isfinite(frame_count)) announced_frames_ = static_cast<std::int64_t>(frame_count);
  if (live_) capture_.set(cv::CAP_PROP_BUFFERSIZE, settings.live_buffer_frames);
  const double width = capture_.get(cv::CAP_PROP_FRAME_WIDTH);
  const double height = capture_.get(cv::CAP_PROP_FRAME_HEIGHT);
  if (width > 0.0 && height > 0.0) announced_size_ = cv::Size(static_cast<int>(width), static_cast<int>(height));
  reader_ = std::thread([this] { readFrames(); });
}

VideoCamera::~VideoCamera() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  reader_.join();
}

double VideoCamera::stamp(std::int64_t index) {
  // Sources without timestamps report 0 or less for every frame after the first; a recording
  // starts at 0, a live source's clock never does.
  const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
  if (std::isfinite(ms) && (ms > 0.0 || (index == 0 && !live_))) return ms * 1e-3;
  if (live_) return steadyNowS();
  return static_cast<double>(index) / fps_;
}

void VideoCamera::readFrames() {
  // Stop signals are for the loop's thread: one delivered here could cut a capture read short
  // (EINTR), which would end the camera instead of stopping the loop.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&stop_signals, signal);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  if (!live_) runAtNormalPriority(settings_.recording_reader_nice);
  for (std::int64_t index = 0;; ++index) {
    if (!waitToRead()) return;
    bool read = false;
    try {
      read = capture_.read(reading_) && !reading_.empty();
    } catch (const cv::Exception&) {
      // A backend that throws has stopped delivering, like one that returns nothing.
    }
    const double t_s = read ? stamp(index) : 0.0;
    const std::int64_t gap = read ? drops_.observe(t_s) : 0;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!read) {
        ended_ = true;
      } else {
        const std::int64_t replaced = has_ready_ ? 1 : 0;
        cv::swap(reading_, ready_);
        has_ready_ = true;
        ready_t_s_ = t_s;
        ready_index_ = index;
        lost_since_taken_ += gap + replaced;
        lost_ += gap + replaced;
      }
    }
    changed_.notify_all();
    if (!read) return;
  }
}

bool VideoCamera::waitToRead() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (stopping_) return false;
    // A live source is read continuously; a recording when its frame has been taken, or,
    // played in real time, also when the frame after the one waiting is due: the one waiting
    // is then replaced, as a live camera's would be.
    if (live_ || !has_ready_) return true;
    if (!settings_.recording_in_real_time || !playing_) {
      changed_.wait(lock);
      continue;
    }
    const double next_due_s = play_offset_s_ + ready_t_s_ + 1.0 / fps_;
    const double wait_s = next_due_s - steadyNowS();
    if (wait_s <= 0.0) return true;
    changed_.wait_for(lock, std::chrono::duration<double>(wait_s));
  }
}

bool VideoCamera::grab(Frame& frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto timeout = std::chrono::duration<double>(settings_.frame_timeout_s);
  changed_.wait_for(lock, timeout, [this] { return has_ready_ || ended_; });
  if (!has_ready_) return false;
  if (!playing_) {
    playing_ = true;
    play_offset_s_ = steadyNowS() - ready_t_s_;
  }
  cv::swap(frame.image, ready_);
  frame.t_s = ready_t_s_;
  frame.index = ready_index_;
  frame.dropped_before = lost_since_taken_;
  lost_since_taken_ = 0;
  has_ready_ = false;
  lock.unlock();
  changed_.notify_all();
  return true;
}

std::int64_t VideoCamera::droppedFrames() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return lost_;
}

}  // namespace ferro::hardware
