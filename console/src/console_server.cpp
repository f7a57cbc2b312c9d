#include "ferro/console/console_server.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <httplib.h>
#include <opencv2/imgcodecs.hpp>

#include "ferro/hardware/thread_priority.hpp"
#include "ferro/hardware/video_recorder.hpp"

namespace ferro::console {
namespace {

const char* const kIndexHtml =
#include "ferro/console/web/index.html.inc"
    ;
const char* const kConsoleJs =
#include "ferro/console/web/console.js.inc"
    ;
const char* const kConsoleCss =
#include "ferro/console/web/console.css.inc"
    ;

constexpr double kMmPerM = 1e3;
constexpr double kDegPerRad = 180.0 / M_PI;
/// The console thread's tick.
constexpr auto kConsoleTick = std::chrono::milliseconds(5);
/// Longest wait of a request for an image newer than the one the page has.
constexpr auto kFrameWait = std::chrono::seconds(1);
/// Seconds a socket may stay silent, and requests one keep-alive connection may carry.
constexpr time_t kSocketTimeoutS = 5;
constexpr std::size_t kKeepAliveRequests = 1000;
/// Tasks waiting at most; finished ones remembered for the page.
constexpr std::size_t kMaxQueuedTasks = 16;
constexpr std::size_t kMaxFinishedTasks = 32;
constexpr std::size_t kTokenBytes = 16;

double steadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

nlohmann::json mm(const Vec2& p_m) { return {p_m.x() * kMmPerM, p_m.y() * kMmPerM}; }

nlohmann::json currents(const Currents& c) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < kNumCoils; ++i) out.push_back(c[i]);
  return out;
}

void answer(httplib::Response& response, int status, const nlohmann::json& body) {
  response.status = status;
  response.set_content(body.dump(), "application/json");
}

void error(httplib::Response& response, int status, const std::string& message) {
  answer(response, status, {{"error", message}});
}

std::string newToken() {
  std::random_device random;
  static const char* const kHex = "0123456789abcdef";
  std::string token;
  for (std::size_t i = 0; i < kTokenBytes; ++i) {
    const unsigned byte = random() & 0xffu;
    token += kHex[byte >> 4];
    token += kHex[byte & 0xfu];
  }
  return token;
}

}  // namespace

bool isLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "::1" || host == "localhost" || host.rfind("127.", 0) == 0;
}

void parseConsoleAddress(const std::string& text, ConsoleSettings& settings) {
  const std::size_t colon = text.rfind(':');
  const std::string host = colon == std::string::npos ? "" : text.substr(0, colon);
  const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) > 65535) {
    throw std::invalid_argument("--console: expected [HOST:]PORT with PORT in 0..65535, got '" + text + "'");
  }
  if (colon != std::string::npos && host.empty()) {
    throw std::invalid_argument("--console: expected a host before ':' in '" + text + "'");
  }
  if (!host.empty()) settings.host = host;
  settings.port = std::stoi(port);
}

ConsoleServer::ConsoleServer(const Rig& rig, const ConsoleSettings& settings, RunInfo info, LiveHandoff& live,
                             TaskInbox& inbox, ControllerOutbox& outbox, hardware::OperatorStop& stop,
                             TaskFactory& factory, FrameRing& frames)
    : rig_(rig),
      settings_(settings),
      info_(std::move(info)),
      live_(live),
      inbox_(inbox),
      outbox_(outbox),
      stop_(stop),
      factory_(factory),
      frames_(frames),
      camera_(rig.camera),
      overlay_(rig, static_cast<int>(std::ceil(info_.duration_s / info_.cycle_s)) + 1, settings.overlay_line_px) {
  if (!isLoopback(settings_.host) && settings_.token.empty()) settings_.token = newToken();
  if (info_.reference) {
    overlay_.setPath(info_.reference.get(), 0.0, info_.duration_s);
  } else if (info_.ball_path) {
    const control::Reference ball(info_.ball_path, control::DeformationSpec{});
    overlay_.setPath(&ball, 0.0, info_.ball_path->duration());
  }
  state_json_ = std::make_shared<const std::string>(stateJson());
}

ConsoleServer::~ConsoleServer() { stop(); }

std::string ConsoleServer::url() const {
  const std::string host = settings_.host.find(':') != std::string::npos ? "[" + settings_.host + "]" : settings_.host;
  return fmt::format("http://{}:{}/", host, port_);
}

void ConsoleServer::start() {
  http_ = std::make_unique<httplib::Server>();
  const int threads = settings_.http_threads;
  http_->new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  http_->set_payload_max_length(settings_.max_body_bytes);
  http_->set_read_timeout(kSocketTimeoutS, 0);
  http_->set_write_timeout(kSocketTimeoutS, 0);
  http_->set_keep_alive_timeout(kSocketTimeoutS);
  http_->set_keep_alive_max_count(kKeepAliveRequests);
  routes();
  port_ = settings_.port == 0 ? http_->bind_to_any_port(settings_.host.c_str())
                              : (http_->bind_to_port(settings_.host.c_str(), settings_.port) ? settings_.port : -1);
  if (port_ < 0) {
    throw std::runtime_error(fmt::format("console: cannot listen on {}:{} (in use, or not an address of this machine)",
                                         settings_.host, settings_.port));
  }
  running_ = true;
  // The loop's thread may run at a real-time priority and start the console: the console's
  // threads (and cpp-httplib's workers, started by the listening one) must not compete with it.
  http_thread_ = std::thread([this] {
    hardware::runAtNormalPriority();
    http_->listen_after_bind();
    listen_ended_ = true;
  });
  // A stop before the server runs would be lost and leave it listening.
  while (!http_->is_running() && !listen_ended_) std::this_thread::sleep_for(kConsoleTick);
  console_thread_ = std::thread([this] {
    hardware::runAtNormalPriority();
    consoleLoop();
  });
}

void ConsoleServer::stop() {
  if (!running_.exchange(false)) return;
  products_changed_.notify_all();
  http_->stop();
  if (http_thread_.joinable()) http_thread_.join();
  if (console_thread_.joinable()) console_thread_.join();
  std::unique_ptr<control::Controller> done;
  while (outbox_.pop(done)) done.reset();
  raw_video_.reset();
  overlay_video_.reset();
}

bool ConsoleServer::authorised(const httplib::Request& request, httplib::Response& response, bool command) const {
  if (settings_.token.empty()) return true;
  if (!command && isLoopback(request.remote_addr)) return true;
  std::string given = request.get_param_value("token");
  const std::string header = request.get_header_value("Authorization");
  if (header.rfind("Bearer ", 0) == 0) given = header.substr(7);
  if (given == settings_.token) return true;
  error(response, 401, given.empty() ? "this console needs its token (Authorization: Bearer TOKEN)" : "wrong token");
  return false;
}

void ConsoleServer::routes() {
  httplib::Server& s = *http_;
  // The page is compiled in: no file is read, so no path can leave it.
  s.Get("/",
        [](const httplib::Request&, httplib::Response& r) { r.set_content(kIndexHtml, "text/html; charset=utf-8"); });
  s.Get("/console.js", [](const httplib::Request&, httplib::Response& r) {
    r.set_content(kConsoleJs, "text/javascript; charset=utf-8");
  });
  s.Get("/console.css",
        [](const httplib::Request&, httplib::Response& r) { r.set_content(kConsoleCss, "text/css; charset=utf-8"); });
  s.Get("/api/state", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, false)) return;
    r.set_content(stateJson(), "application/json");
  });
  s.Get("/api/frame.jpg", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, false)) return;
    // ?after=CYCLE waits (up to a second) for an image newer than the one the page shows, so
    // that a page asking again at once gets every image made and no image twice; without it,
    // the image of the newest cycle the console has.
    long after = latest_cycle_.load() - 1;
    if (q.has_param("after")) {
      const std::string text = q.get_param_value("after");
      // strtol on the whole text: "5-" or "--5" passed a character check and made std::stol throw.
      char* end = nullptr;
      errno = 0;
      after = text.empty() || text.size() > 18 ? 0 : std::strtol(text.c_str(), &end, 10);
      if (end == nullptr || end != text.c_str() + text.size() || errno == ERANGE) {
        return error(r, 400, "after: expected a cycle number");
      }
    }
    std::shared_ptr<const std::string> jpeg;
    long cycle = -1;
    {
      std::unique_lock<std::mutex> lock(products_mutex_);
      // Images are encoded only for requests waiting for one (consoleLoop): never more than
      // the clients ask for, and at most one per frame_period_s however many ask.
      ++frame_waiters_;
      products_changed_.wait_for(lock, kFrameWait, [&] { return !running_ || (frame_jpeg_ && frame_cycle_ > after); });
      --frame_waiters_;
      jpeg = frame_jpeg_;
      cycle = frame_cycle_;
    }
    if (!jpeg) return error(r, 503, "no image yet (the run has no camera, or has not started)");
    r.set_header("Cache-Control", "no-store");
    r.set_header("X-Ferro-Cycle", fmt::format("{}", cycle));
    r.set_content(*jpeg, "image/jpeg");
  });
  s.Get("/api/events", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, false)) return;
    if (event_streams_.fetch_add(1) >= settings_.max_event_streams) {
      --event_streams_;
      return error(r, 503, fmt::format("too many event streams open ({})", settings_.max_event_streams));
    }
    r.set_header("Cache-Control", "no-store");
    auto last = std::make_shared<std::uint64_t>(0);
    r.set_chunked_content_provider(
        "text/event-stream",
        [this, last](std::size_t, httplib::DataSink& sink) {
          std::shared_ptr<const std::string> state;
          {
            std::unique_lock<std::mutex> lock(products_mutex_);
            products_changed_.wait_for(lock, std::chrono::duration<double>(settings_.events_period_s * 4),
                                       [&] { return !running_ || state_version_ != *last; });
            if (!running_) return false;
            *last = state_version_;
            state = state_json_;
          }
          const std::string message = "data: " + *state + "\n\n";
          return sink.write(message.data(), message.size());
        },
        [this](bool) { --event_streams_; });
  });
  s.Get("/api/tasks", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, false)) return;
    const std::lock_guard<std::mutex> lock(tasks_mutex_);
    nlohmann::json list = nlohmann::json::array();
    for (const nlohmann::json& f : finished_) list.push_back(f);
    if (running_task_)
      list.push_back(taskJson(running_task_->id, running_task_->description, paused_ ? "paused" : "running"));
    for (const TaskEntry& t : queue_) list.push_back(taskJson(t.id, t.description, "queued"));
    answer(r, 200, {{"tasks", list}});
  });
  s.Post("/api/stop", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, true)) return;
    stop_.request();
    double t_s = 0.0;
    {
      const std::lock_guard<std::mutex> lock(tasks_mutex_);
      t_s = latest_.t_s;
    }
    // The loop's time when the request came: the coils are zero within a cycle or two of it.
    answer(r, 200, {{"stop", "operator"}, {"t_s", t_s}});
  });
  s.Post("/api/task", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, true)) return;
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(q.body);
    } catch (const nlohmann::json::exception& e) {
      return error(r, 400, std::string("the task is not JSON: ") + e.what());
    }
    TaskEntry entry;
    try {
      entry.request = parseTaskRequest(body, camera_);
    } catch (const TaskError& e) {
      return error(r, 400, e.what());
    }
    const std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (queue_.size() >= kMaxQueuedTasks) return error(r, 503, "the task queue is full");
    entry.id = next_id_++;
    entry.description = toString(entry.request.kind);
    if (running_task_ || paused_) {
      queue_.push_back(entry);
      return answer(r, 202, taskJson(entry.id, entry.description, "queued"));
    }
    std::string problem;
    if (!handOver(entry.id, entry.request, problem)) return error(r, 400, problem);
    running_task_ = entry;
    running_task_->description = running_built_->description;
    nlohmann::json accepted = taskJson(entry.id, running_task_->description, "running");
    if (running_built_->done_tolerance_m > 0.0) accepted["goal_mm"] = mm(running_built_->goal_m);
    answer(r, 202, accepted);
  });
  s.Post("/api/pause", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, true)) return;
    const std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (paused_) return error(r, 409, "already paused");
    std::string problem;
    TaskRequest hold;
    hold.kind = TaskKind::kHold;
    if (!handOver(next_id_++, hold, problem)) return error(r, 409, problem);
    paused_ = true;
    answer(r, 200, {{"paused", true}});
  });
  s.Post("/api/resume", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, true)) return;
    const std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (!paused_) return error(r, 409, "not paused");
    // The task in force when paused starts again from where things are now; with none, the
    // droplet stays held and the queue goes on.
    std::string problem;
    paused_ = false;
    if (running_task_ && !handOver(running_task_->id, running_task_->request, problem)) {
      finished_.push_back(taskJson(running_task_->id, running_task_->description, "failed"));
      finished_.back()["error"] = problem;
      running_task_.reset();
    }
    answer(r, 200, {{"paused", false}});
  });
  s.Post("/api/record", [this](const httplib::Request& q, httplib::Response& r) {
    if (!authorised(q, r, true)) return;
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(q.body);
    } catch (const nlohmann::json::exception& e) {
      return error(r, 400, std::string("not JSON: ") + e.what());
    }
    if (!body.is_object() || !body.contains("on") || !body["on"].is_boolean()) {
      return error(r, 400, "on: expected true or false");
    }
    const std::string problem = setRecording(body["on"].get<bool>());
    if (!problem.empty()) return error(r, 409, problem);
    answer(r, 200, {{"recording", recording_.load()}});
  });
  s.set_error_handler([](const httplib::Request& q, httplib::Response& r) {
    if (!r.body.empty()) return;
    const std::string what = r.status == 404   ? "no such page or endpoint: " + q.path
                             : r.status == 413 ? "the request is too large"
                                               : fmt::format("HTTP {}", r.status);
    error(r, r.status, what);
  });
}

nlohmann::json ConsoleServer::taskJson(int id, const std::string& description, const char* state) const {
  return {{"id", id}, {"description", description}, {"state", state}};
}

bool ConsoleServer::handOver(int id, const TaskRequest& request, std::string& problem) {
  if (!have_latest_) {
    problem = "the run has not started yet";
    return false;
  }
  BuiltTask built;
  try {
    built = factory_.build(request, latest_);
  } catch (const TaskError& e) {
    problem = e.what();
    return false;
  } catch (const std::exception& e) {
    problem = std::string("the task could not be built: ") + e.what();
    return false;
  }
  PreparedTask prepared{id, std::move(built.controller)};
  if (!inbox_.push(std::move(prepared))) {
    problem = "the loop has not taken the previous task yet; try again";
    return false;
  }
  if (built.reference) {
    overlay_.setPath(built.reference.get(), built.path_from_s, built.path_to_s);
  } else if (built.ball_path) {
    const control::Reference ball(built.ball_path, control::DeformationSpec{});
    overlay_.setPath(&ball, 0.0, built.ball_path->duration());
  }
  running_built_ = std::move(built);
  return true;
}

void ConsoleServer::advanceQueue(const LiveSnapshot& s) {
  if (paused_) return;
  // A task counts from the first cycle the loop ran it.
  if (running_task_ && running_built_ && s.task_id == running_task_->id) {
    const BuiltTask& b = *running_built_;
    const bool done = b.done_tolerance_m > 0.0
                          ? s.estimate.has_ball && (s.estimate.ball_position - b.goal_m).norm() <= b.done_tolerance_m
                          : s.t_s >= b.done_at_s;
    if (done) {
      finished_.push_back(taskJson(running_task_->id, running_task_->description, "done"));
      finished_.back()["done_at_s"] = s.t_s;
      if (finished_.size() > kMaxFinishedTasks) finished_.erase(finished_.begin());
      running_task_.reset();
    }
  }
  while (!queue_.empty() && !running_task_) {
    TaskEntry next = queue_.front();
    queue_.pop_front();
    std::string problem;
    if (handOver(next.id, next.request, problem)) {
      running_task_ = next;
      running_task_->description = running_built_->description;
    } else {
      finished_.push_back(taskJson(next.id, next.description, "failed"));
      finished_.back()["error"] = problem;
    }
  }
}

std::string ConsoleServer::stateJson() const {
  const std::lock_guard<std::mutex> lock(products_mutex_);
  return state_json_ ? *state_json_ : std::string("{}");
}

void ConsoleServer::noteLatest(const LiveSnapshot& s) {
  const std::lock_guard<std::mutex> lock(tasks_mutex_);
  // Everything but the image, which stays the handoff's buffer.
  latest_ = s;
  latest_.frame.release();
  have_latest_ = true;
  latest_cycle_ = s.cycle;
  advanceQueue(s);
}

void ConsoleServer::refresh(const LiveSnapshot& s) {
  nlohmann::json j;
  {
    const std::lock_guard<std::mutex> lock(tasks_mutex_);
    // The transport's phase in the paper's state machine; null for a task that is not one.
    const char* phase = control::toString(s.phase);
    nlohmann::json task = {{"id", s.task_id},
                           {"paused", paused_},
                           {"phase", *phase != '\0' ? nlohmann::json(phase) : nlohmann::json(nullptr)}};
    if (running_task_) {
      task["description"] = running_task_->description;
    } else if (s.task_id == 0) {
      task["description"] = info_.task_description;
    } else {
      task["description"] = "holding at the end of the last task";
    }
    j["task"] = task;
    nlohmann::json queue = nlohmann::json::array();
    for (const TaskEntry& t : queue_) queue.push_back(taskJson(t.id, t.description, "queued"));
    j["queue"] = queue;
    nlohmann::json finished = nlohmann::json::array();
    for (const nlohmann::json& f : finished_) finished.push_back(f);
    j["finished"] = finished;
  }
  j["t_s"] = s.t_s;
  j["cycle"] = s.cycle;
  j["scenario"] = info_.scenario;
  j["controller"] = info_.controller;
  j["duration_s"] = info_.duration_s;
  const Vec2 droplet_px = camera_.toPixel(s.estimate.droplet_position);
  j["droplet"] = {{"mm", mm(s.estimate.droplet_position)},
                  {"px", {droplet_px.x(), droplet_px.y()}},
                  {"sigma", s.estimate.droplet_sigma},
                  {"angle_deg", std::atan2(s.estimate.droplet_axis.y(), s.estimate.droplet_axis.x()) * kDegPerRad},
                  {"lost", s.estimate.lost}};
  nlohmann::json objects = nlohmann::json::array();
  if (s.estimate.has_ball) {
    const Vec2 ball_px = camera_.toPixel(s.estimate.ball_position);
    objects.push_back({{"id", 0},
                       {"kind", "ball"},
                       {"mm", mm(s.estimate.ball_position)},
                       {"px", {ball_px.x(), ball_px.y()}},
                       {"diameter_mm", rig_.ball.diameter_m * kMmPerM},
                       {"seen", s.seen.ball_found}});
  }
  j["objects"] = objects;
  if (s.has_reference) {
    j["reference"] = {{"mm", mm(s.reference)}};
    j["error_mm"] = (s.estimate.droplet_position - s.reference).norm() * kMmPerM;
  } else {
    j["reference"] = nullptr;
    j["error_mm"] = nullptr;
  }
  nlohmann::json plan = {{"droplet_mm", nlohmann::json::array()}, {"ball_mm", nlohmann::json::array()}};
  for (int k = 0; k < s.planned_count; ++k) plan["droplet_mm"].push_back(mm(s.planned[static_cast<size_t>(k)]));
  for (int k = 0; k < s.planned_ball_count; ++k) plan["ball_mm"].push_back(mm(s.planned_ball[static_cast<size_t>(k)]));
  j["plan"] = plan;
  // Numbered from 1, as in summary.json, the scenario files and the paper.
  nlohmann::json dead = nlohmann::json::array();
  for (int c = 0; c < kNumCoils; ++c) {
    if (s.coil_dead[static_cast<size_t>(c)]) dead.push_back(c + 1);
  }
  j["dead_coils"] = dead;
  j["currents_a"] = currents(s.sent);
  j["commanded_a"] = currents(s.commanded);
  j["max_current_a"] = rig_.coils.max_current_a;
  j["power_w"] = rig_.coils.resistance_ohm * s.sent.squaredNorm();
  j["solve_ms"] = s.solve_ms;
  j["cycle_ms"] = s.cycle_ms;
  j["budget_ms"] = info_.budget_ms;
  j["status"] = control::toString(s.status);
  j["fallback"] = s.fallback;
  j["stop"] = hardware::toString(s.stop);
  j["link"] = {{"commands", s.link.commands},
               {"replies", s.link.replies},
               {"missing_replies", s.link.missing_replies},
               {"late_replies", s.link.late_replies},
               {"corrupt_replies", s.link.corrupt_replies},
               {"fault", s.link.detail}};
  j["fallbacks"] = s.fallbacks;
  j["overruns"] = s.overruns;
  j["dropped_frames"] = s.dropped_frames;
  j["recording"] = {{"on", recording_.load()}, {"frames", recorded_frames_}, {"dropped", frames_.dropped()}};
  j["camera"] = {{"width", camera_.width()}, {"height", camera_.height()}};
  auto text = std::make_shared<const std::string>(j.dump());
  {
    const std::lock_guard<std::mutex> lock(products_mutex_);
    state_json_ = std::move(text);
    ++state_version_;
  }
  products_changed_.notify_all();
}

void ConsoleServer::drawFrame(const LiveSnapshot& s) {
  if (!s.has_frame) return;
  std::unique_lock<std::mutex> lock(tasks_mutex_);
  control::ReferenceSample target;
  target.path.position = s.has_reference  ? s.reference
                         : running_built_ ? running_built_->goal_m
                                          : s.estimate.droplet_position;
  overlay_.draw(s.frame, s.seen, target, {s.planned.data(), static_cast<std::size_t>(s.planned_count)},
                {s.planned_ball.data(), static_cast<std::size_t>(s.planned_ball_count)}, s.t_s, annotated_);
  overlay_.drawGuides(annotated_);
  lock.unlock();
  cv::imencode(".jpg", annotated_, jpeg_, {cv::IMWRITE_JPEG_QUALITY, settings_.jpeg_quality});
  ++images_encoded_;
  auto jpeg = std::make_shared<const std::string>(jpeg_.begin(), jpeg_.end());
  {
    const std::lock_guard<std::mutex> products(products_mutex_);
    frame_jpeg_ = std::move(jpeg);
    frame_cycle_ = s.cycle;
  }
  products_changed_.notify_all();
}

std::string ConsoleServer::setRecording(bool on) {
  const std::lock_guard<std::mutex> lock(tasks_mutex_);
  if (on == recording_.load()) return "";
  if (on && settings_.record_dir.empty()) return "this run has no folder to record into";
  recording_ = on;
  frames_.setEnabled(on);
  return "";
}

void ConsoleServer::record(const LiveSnapshot& s) {
  if (!raw_video_) {
    std::filesystem::create_directories(settings_.record_dir);
    const double fps = 1.0 / info_.cycle_s;
    const cv::Size size(s.frame.cols, s.frame.rows);
    raw_video_ = std::make_unique<hardware::VideoRecorder>(settings_.record_dir + "/raw.mkv", fps, size);
    overlay_video_ = std::make_unique<hardware::VideoRecorder>(settings_.record_dir + "/overlay.avi", fps, size,
                                                               hardware::VideoRecorder::Codec::kShareable);
  }
  raw_video_->write(s.frame);
  const std::lock_guard<std::mutex> lock(tasks_mutex_);
  control::ReferenceSample target;
  target.path.position = s.has_reference ? s.reference : s.estimate.droplet_position;
  overlay_.draw(s.frame, s.seen, target, {s.planned.data(), static_cast<std::size_t>(s.planned_count)},
                {s.planned_ball.data(), static_cast<std::size_t>(s.planned_ball_count)}, s.t_s, annotated_);
  overlay_.drawGuides(annotated_);
  overlay_video_->write(annotated_);
  ++recorded_frames_;
}

void ConsoleServer::consoleLoop() {
  double last_state_s = -1e9;
  // A snapshot taken but not yet shown: the newest must be shown even if the loop then pauses.
  bool state_due = false;
  bool frame_due = false;
  while (running_) {
    std::unique_ptr<control::Controller> done;
    while (outbox_.pop(done)) done.reset();
    while (const LiveSnapshot* frame = frames_.oldest()) {
      try {
        if (frame->has_frame) record(*frame);
      } catch (const std::exception& e) {
        fmt::print(stderr, "console: recording stopped: {}\n", e.what());
        setRecording(false);
      }
      frames_.release();
    }
    if (live_.fetch()) {
      noteLatest(live_.front());
      state_due = frame_due = true;
    }
    const LiveSnapshot& s = live_.front();
    const double now = steadyNowS();
    // The last report of a run (its stop) is shown at once.
    if (state_due && (now - last_state_s >= settings_.events_period_s || s.stop != hardware::StopReason::kNone)) {
      refresh(s);
      last_state_s = now;
      state_due = false;
    }
    if (frame_due && frame_waiters_.load() > 0 && now - last_frame_t_ >= settings_.frame_period_s) {
      drawFrame(s);
      last_frame_t_ = now;
      frame_due = false;
    }
    std::this_thread::sleep_for(kConsoleTick);
  }
}

}  // namespace ferro::console
