#pragma once
// The operator console (docs/console.md): a local web page and the HTTP API behind it, served
// while the rig loop runs. Two threads of its own and cpp-httplib's workers do everything the
// page needs — the state as JSON, the overlay image as JPEG, the event stream, the operator's
// tasks built into controllers — so that the loop only publishes a snapshot per cycle and
// takes a prepared controller between cycles (LivePublisher, TaskSwitch).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "ferro/console/frame_ring.hpp"
#include "ferro/console/live_publisher.hpp"
#include "ferro/console/overlay.hpp"
#include "ferro/console/task_request.hpp"
#include "ferro/console/task_switch.hpp"
#include "ferro/hardware/stop_request.hpp"
#include "ferro/hardware/video_recorder.hpp"
#include "ferro/model/rig.hpp"

namespace httplib {
class Server;
class Request;
class Response;
}  // namespace httplib

namespace ferro::console {

struct ConsoleSettings {
  std::string host = "127.0.0.1";
  /// 0: any free port (port() says which).
  int port = 0;
  /// Required on every command request (and on reads from other hosts); empty on loopback for
  /// none. Bound to another address without one, the console makes one up and prints it.
  std::string token;
  std::size_t max_body_bytes = 16 * 1024;
  /// Connections served at once, and of them the event streams.
  int http_threads = 8;
  int max_event_streams = 4;
  /// How often the event stream sends the state [s], and the console refreshes it.
  double events_period_s = 0.05;
  /// The live image: at most this often re-encoded [s], JPEG quality, line width [px].
  double frame_period_s = 0.04;
  int jpeg_quality = 80;
  int overlay_line_px = 2;
  /// Where a recording goes (raw.mkv, overlay.avi); empty: recording is refused.
  std::string record_dir;
};

/// Parses `[HOST:]PORT`. Throws std::invalid_argument naming what is wrong.
void parseConsoleAddress(const std::string& text, ConsoleSettings& settings);
/// True for 127.0.0.1, ::1 and localhost.
bool isLoopback(const std::string& host);

/// What the page shows of the run that does not change while it runs.
struct RunInfo {
  std::string scenario;
  std::string controller;
  double duration_s = 0.0;
  double cycle_s = 0.02;
  double budget_ms = 0.0;
  /// The run's own task: its kind and description, and its droplet reference for drawing.
  std::string task_kind;
  std::string task_description;
  std::shared_ptr<const control::Reference> reference;
  std::shared_ptr<const control::Path> ball_path;
};

class ConsoleServer {
 public:
  /// Everything given must outlive the server.
  ConsoleServer(const Rig& rig, const ConsoleSettings& settings, RunInfo info, LiveHandoff& live, TaskInbox& inbox,
                ControllerOutbox& outbox, hardware::OperatorStop& stop, TaskFactory& factory, FrameRing& frames);
  ~ConsoleServer();
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  /// Binds and starts serving. Throws std::runtime_error when the address cannot be bound.
  void start();
  /// Stops serving and joins the threads (also on destruction). Idempotent.
  void stop();
  int port() const { return port_; }
  std::string url() const;
  const std::string& token() const { return settings_.token; }

  /// The state as GET /api/state gives it (for tests).
  std::string stateJson() const;
  /// Images encoded so far: one for each new cycle a request waited for, at most one per
  /// frame_period_s (for tests).
  std::int64_t imagesEncoded() const { return images_encoded_.load(); }

 private:
  struct TaskEntry {
    int id = 0;
    TaskRequest request;
    std::string description;
  };

  void routes();
  bool authorised(const httplib::Request& request, httplib::Response& response, bool command) const;
  void consoleLoop();
  /// Keeps the newest state for building tasks, and moves the queue on.
  void noteLatest(const LiveSnapshot& s);
  void refresh(const LiveSnapshot& s);
  void drawFrame(const LiveSnapshot& s);
  /// Builds the task into a controller and hands it to the loop; false (with `error`) when it
  /// cannot be.
  bool handOver(int id, const TaskRequest& request, std::string& error);
  void advanceQueue(const LiveSnapshot& s);
  nlohmann::json taskJson(int id, const std::string& description, const char* state) const;
  void record(const LiveSnapshot& s);
  std::string setRecording(bool on);

  Rig rig_;
  ConsoleSettings settings_;
  RunInfo info_;
  LiveHandoff& live_;
  TaskInbox& inbox_;
  ControllerOutbox& outbox_;
  hardware::OperatorStop& stop_;
  TaskFactory& factory_;
  FrameRing& frames_;
  estimation::CameraModel camera_;
  std::unique_ptr<httplib::Server> http_;
  std::thread http_thread_;
  std::thread console_thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> listen_ended_{false};
  std::atomic<int> event_streams_{0};
  int port_ = 0;

  /// What the handlers serve, replaced whole by the console thread.
  mutable std::mutex products_mutex_;
  std::shared_ptr<const std::string> state_json_;
  std::shared_ptr<const std::string> frame_jpeg_;
  long frame_cycle_ = -1;
  std::condition_variable products_changed_;
  std::uint64_t state_version_ = 0;

  /// The console thread's own: the latest snapshot, the drawing, the tasks.
  std::mutex tasks_mutex_;
  LiveSnapshot latest_;
  bool have_latest_ = false;
  Overlay overlay_;
  cv::Mat annotated_;
  std::vector<unsigned char> jpeg_;
  double last_frame_t_ = -1e9;
  /// Image requests waiting for an image newer than the last one made,
  /// and the newest cycle the console has seen.
  std::atomic<int> frame_waiters_{0};
  std::atomic<long> latest_cycle_{-1};
  std::atomic<std::int64_t> images_encoded_{0};
  std::deque<TaskEntry> queue_;
  std::optional<TaskEntry> running_task_;
  std::optional<BuiltTask> running_built_;
  std::optional<TaskEntry> paused_task_;
  bool paused_ = false;
  int next_id_ = 1;
  std::vector<nlohmann::json> finished_;
  /// Recording.
  std::atomic<bool> recording_{false};
  std::unique_ptr<hardware::VideoRecorder> raw_video_;
  std::unique_ptr<hardware::VideoRecorder> overlay_video_;
  std::int64_t recorded_frames_ = 0;
};

}  // namespace ferro::console
