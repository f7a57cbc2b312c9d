// The console's HTTP API with a real client: every endpoint, the page, bad requests, limits and
// the token. The loop's side is played by the test: it publishes snapshots and takes the
// controllers the console hands over.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <thread>

#include <opencv2/videoio.hpp>

#include <gtest/gtest.h>

#include "ferro/console/console_server.hpp"
#include "ferro/hardware/thread_priority.hpp"
#include "ferro/model/rig.hpp"
// After Eigen: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's parameter names.
#include <httplib.h>

namespace ferro::console {
namespace {

using nlohmann::json;

class Constant final : public control::Controller {
 public:
  explicit Constant(double a) { command_.currents.setConstant(a); }
  const control::Command& step(const Estimate&, double) override { return command_; }
  void reset() override {}
  std::string name() const override { return "constant"; }

 private:
  control::Command command_;
};

/// Builds every task as a constant current naming its kind; refuses transports with no ball.
class FakeFactory final : public TaskFactory {
 public:
  BuiltTask build(const TaskRequest& request, const LiveSnapshot& now) override {
    if (request.kind == TaskKind::kTransport && !now.estimate.has_ball) throw TaskError("ball: no ball is tracked");
    BuiltTask b;
    b.controller = std::make_unique<Constant>(0.1);
    b.description = toString(request.kind);
    b.done_at_s = now.t_s + done_after_s;
    ++built;
    return b;
  }
  double done_after_s = 1e9;
  int built = 0;
};

class ConsoleServerTest : public ::testing::Test {
 protected:
  ConsoleServerTest() : live(sizedSnapshot(rig.camera.width_px, rig.camera.height_px)), frames(2, 8, 8) {}

  void start(const ConsoleSettings& s = ConsoleSettings{}) {
    RunInfo info;
    info.scenario = "test";
    info.controller = "constant";
    info.duration_s = 10.0;
    info.task_description = "the run's own";
    info.reference =
        std::make_shared<const control::Reference>(control::makeStationary(Vec2::Zero()), control::DeformationSpec{});
    server = std::make_unique<ConsoleServer>(rig, s, info, live, inbox, outbox, stop, factory, frames);
    server->start();
    client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
    client->set_read_timeout(5, 0);
  }

  /// The loop publishes cycle k (after `fill` has its say); waits until the console shows it.
  void publish(long k, bool ball = false, const std::function<void(LiveSnapshot&)>& fill = {}) {
    LiveSnapshot& s = live.back();
    s.cycle = k;
    s.t_s = 0.02 * k;
    s.has_frame = true;
    s.estimate.droplet_position = Vec2(1e-3, 2e-3);
    s.estimate.has_ball = ball;
    s.estimate.ball_position = Vec2(-3e-3, 0.0);
    s.phase = control::TaskPhase::kNone;
    s.planned_count = s.planned_ball_count = 0;
    s.coil_dead = {};
    if (fill) fill(s);
    live.publish();
    for (int i = 0; i < 200; ++i) {
      if (json::parse(server->stateJson()).value("cycle", -1L) == k) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    FAIL() << "the console never showed cycle " << k;
  }

  httplib::Result postJson(const std::string& path, const std::string& body, const httplib::Headers& headers = {}) {
    return client->Post(path.c_str(), headers, body, "application/json");
  }

  Rig rig = loadRig("paper");
  LiveHandoff live;
  TaskInbox inbox;
  ControllerOutbox outbox;
  hardware::OperatorStop stop;
  FakeFactory factory;
  FrameRing frames;
  std::unique_ptr<ConsoleServer> server;
  std::unique_ptr<httplib::Client> client;
};

TEST_F(ConsoleServerTest, ServesThePageItsScriptAndStyleAndNothingElse) {
  start();
  auto page = client->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<title>Ferro console</title>"), std::string::npos);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(client->Get("/console.js")->status, 200);
  EXPECT_EQ(client->Get("/console.css")->status, 200);
  for (const char* path : {"/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/web/index.html", "/api/nothing"}) {
    auto r = client->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(r->body.find("root:"), std::string::npos) << path;
  }
}

TEST_F(ConsoleServerTest, TheStateFollowsTheLoopAndTheFrameIsAJpeg) {
  start();
  EXPECT_EQ(client->Get("/api/frame.jpg")->status, 503);  // no image yet
  publish(3, true);
  const json state = json::parse(client->Get("/api/state")->body);
  EXPECT_EQ(state["cycle"], 3);
  EXPECT_NEAR(state["droplet"]["mm"][0].get<double>(), 1.0, 1e-9);
  ASSERT_EQ(state["objects"].size(), 1u);
  EXPECT_EQ(state["objects"][0]["kind"], "ball");
  EXPECT_EQ(state["task"]["description"], "the run's own");
  EXPECT_EQ(state["currents_a"].size(), 5u);
  // The image is made once someone asks for it.
  std::string jpeg;
  for (int k = 4; k < 60 && jpeg.empty(); ++k) {
    publish(k);
    auto r = client->Get("/api/frame.jpg");
    if (r && r->status == 200) jpeg = r->body;
  }
  ASSERT_GT(jpeg.size(), 100u);
  // Asked for an image newer than one far ahead, the console waits, then gives the newest.
  auto later = client->Get("/api/frame.jpg?after=1000000");
  ASSERT_TRUE(later);
  EXPECT_EQ(later->status, 200);
  for (const char* bad : {"x", "5-", "--5", "", "1e3", "99999999999999999999"}) {
    EXPECT_EQ(client->Get(std::string("/api/frame.jpg?after=") + bad)->status, 400) << bad;
  }
  EXPECT_EQ(static_cast<unsigned char>(jpeg[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(jpeg[1]), 0xD8);
}

TEST_F(ConsoleServerTest, ImagesAreEncodedOnlyForRequestsWaitingForOne) {
  start();
  for (long k = 1; k <= 20; ++k) publish(k);
  EXPECT_EQ(server->imagesEncoded(), 0);
  // Without `after`, the image of the newest cycle the console has: made for this request.
  auto r = client->Get("/api/frame.jpg");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("X-Ferro-Cycle"), "20");
  EXPECT_EQ(server->imagesEncoded(), 1);
  // Cycles nobody asks an image of are not encoded, however soon after a request they come.
  for (long k = 21; k <= 40; ++k) publish(k);
  EXPECT_EQ(server->imagesEncoded(), 1);
  // Asked again, the newest again; the one before is not served as if it were.
  r = client->Get("/api/frame.jpg");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("X-Ferro-Cycle"), "40");
  EXPECT_EQ(server->imagesEncoded(), 2);
}

TEST_F(ConsoleServerTest, TheStateShowsTheTransportsPhaseThePlansAndTheDeadCoils) {
  start();
  publish(1, true, [](LiveSnapshot& s) {
    s.phase = control::TaskPhase::kPush;
    s.planned_count = 2;
    s.planned[0] = Vec2(1e-3, 2e-3);
    s.planned[1] = Vec2(1.5e-3, 2e-3);
    s.planned_ball_count = 3;
    s.planned_ball[0] = Vec2(-3e-3, 0.0);
    s.planned_ball[1] = Vec2(-2.9e-3, 0.1e-3);
    s.planned_ball[2] = Vec2(-2.8e-3, 0.2e-3);
    s.coil_dead[2] = true;
    s.coil_dead[4] = true;
  });
  json state = json::parse(client->Get("/api/state")->body);
  EXPECT_EQ(state["task"]["phase"], "push");
  ASSERT_EQ(state["plan"]["droplet_mm"].size(), 2u);
  EXPECT_NEAR(state["plan"]["droplet_mm"][1][0].get<double>(), 1.5, 1e-9);
  ASSERT_EQ(state["plan"]["ball_mm"].size(), 3u);
  EXPECT_NEAR(state["plan"]["ball_mm"][2][0].get<double>(), -2.8, 1e-9);
  EXPECT_NEAR(state["plan"]["ball_mm"][2][1].get<double>(), 0.2, 1e-9);
  // Numbered from 1, as in summary.json.
  EXPECT_EQ(state["dead_coils"], json::array({3, 5}));

  publish(2, false, [](LiveSnapshot& s) { s.phase = control::TaskPhase::kAdjust; });
  state = json::parse(client->Get("/api/state")->body);
  EXPECT_EQ(state["task"]["phase"], "adjust");
  EXPECT_TRUE(state["plan"]["ball_mm"].empty());
  EXPECT_TRUE(state["dead_coils"].empty());
  // A task that is not a transport has no phase.
  publish(3);
  state = json::parse(client->Get("/api/state")->body);
  EXPECT_TRUE(state["task"]["phase"].is_null());
}

/// Threads of this process under SCHED_FIFO (field 41 of /proc/self/task/TID/stat is the policy).
int realtimeThreads() {
  int count = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream stat(task.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    // The command name (field 2) may hold spaces: count fields after its closing parenthesis.
    std::istringstream rest(text.substr(text.rfind(')') + 2));
    std::string field;
    for (int i = 3; i <= 41 && rest >> field; ++i) {
      if (i == 41 && field == "1") ++count;
    }
  }
  return count;
}

TEST_F(ConsoleServerTest, StartedByARealTimeLoopItsThreadsRunAtNormalPriority) {
  int realtime_while_serving = -1;
  bool permitted = true;
  std::thread loop([&] {
    if (!hardware::runAtRealtimePriority(10).realtime) {
      permitted = false;
      return;
    }
    start();
    publish(1);
    ASSERT_EQ(client->Get("/api/frame.jpg")->status, 200);  // the workers and the console thread at work
    realtime_while_serving = realtimeThreads();
    server->stop();
  });
  loop.join();
  if (!permitted) GTEST_SKIP() << "real-time scheduling not permitted here";
  // The loop's thread only: not the listener, its workers nor the console's own thread.
  EXPECT_EQ(realtime_while_serving, 1);
}

TEST_F(ConsoleServerTest, TheEventStreamSendsTheState) {
  start();
  publish(1);
  std::string received;
  std::thread loop([&] {
    for (long k = 2; k < 40; ++k) {
      LiveSnapshot& s = live.back();
      s.cycle = k;
      live.publish();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  client->Get("/api/events", [&](const char* data, std::size_t n) {
    received.append(data, n);
    return received.find("\n\n") == std::string::npos;  // one event is enough
  });
  loop.join();
  ASSERT_EQ(received.rfind("data: ", 0), 0u) << received;
  EXPECT_NO_THROW(json::parse(received.substr(6, received.find("\n\n") - 6)));
}

TEST_F(ConsoleServerTest, StopPauseResumeAndTasksReachTheLoop) {
  start();
  publish(1, true);
  auto r = postJson("/api/task", R"({"kind": "move", "to_mm": [2, 2]})");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(json::parse(r->body)["state"], "running");
  PreparedTask handed;
  ASSERT_TRUE(inbox.tryPop(handed));
  EXPECT_EQ(handed.id, 1);
  r = postJson("/api/task", R"({"kind": "transport", "to_mm": [4, 0]})");
  EXPECT_EQ(json::parse(r->body)["state"], "queued");
  const json tasks = json::parse(client->Get("/api/tasks")->body)["tasks"];
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0]["state"], "running");
  EXPECT_EQ(tasks[1]["state"], "queued");

  EXPECT_EQ(postJson("/api/pause", "")->status, 200);
  EXPECT_EQ(postJson("/api/pause", "")->status, 409);
  ASSERT_TRUE(inbox.tryPop(handed));  // the hold
  EXPECT_EQ(postJson("/api/resume", "")->status, 200);
  ASSERT_TRUE(inbox.tryPop(handed));  // the move again, from where things are now
  EXPECT_EQ(handed.id, 1);
  EXPECT_EQ(postJson("/api/resume", "")->status, 409);

  EXPECT_FALSE(stop.requested());
  EXPECT_EQ(postJson("/api/stop", "")->status, 200);
  EXPECT_TRUE(stop.requested());
}

TEST_F(ConsoleServerTest, AFinishedTaskStartsTheNextInTheQueue) {
  factory.done_after_s = 0.1;
  start();
  publish(1, true);
  ASSERT_EQ(postJson("/api/task", R"({"kind": "move", "to_mm": [2, 2]})")->status, 202);
  ASSERT_EQ(postJson("/api/task", R"({"kind": "hold"})")->status, 202);
  PreparedTask handed;
  ASSERT_TRUE(inbox.tryPop(handed));
  EXPECT_FALSE(inbox.tryPop(handed));
  // The loop runs task 1 past its end.
  LiveSnapshot& s = live.back();
  s.task_id = 1;
  publish(20, true);
  live.back().task_id = 1;
  publish(21, true);
  ASSERT_TRUE(inbox.tryPop(handed));
  EXPECT_EQ(handed.id, 2);
  const json state = json::parse(server->stateJson());
  ASSERT_EQ(state["finished"].size(), 1u);
  EXPECT_EQ(state["finished"][0]["state"], "done");
}

TEST_F(ConsoleServerTest, BadRequestsGetA4xxWithAMessage) {
  start();
  publish(1);
  auto r = postJson("/api/task", "{not json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(json::parse(r->body)["error"].get<std::string>().find("not JSON"), std::string::npos);
  r = postJson("/api/task", R"({"kind": "teleport"})");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("teleport"), std::string::npos);
  r = postJson("/api/task", R"({"kind": "transport", "to_mm": [1, 1]})");  // no ball in view
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("no ball"), std::string::npos);
  EXPECT_EQ(factory.built, 0);
  r = postJson("/api/task", std::string(20000, ' '));
  EXPECT_EQ(r->status, 413);
  r = postJson("/api/record", R"({"on": "yes"})");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(client->Get("/api/stop")->status, 404);  // commands are POSTs
  EXPECT_FALSE(stop.requested());
}

TEST_F(ConsoleServerTest, WithATokenCommandsNeedItAndLoopbackReadsDoNot) {
  ConsoleSettings s;
  s.token = "secret";
  start(s);
  publish(1);
  auto r = postJson("/api/stop", "");
  EXPECT_EQ(r->status, 401);
  EXPECT_NE(r->body.find("needs its token"), std::string::npos);
  r = postJson("/api/stop", "", {{"Authorization", "Bearer wrong"}});
  EXPECT_EQ(r->status, 401);
  EXPECT_NE(r->body.find("wrong token"), std::string::npos);
  EXPECT_FALSE(stop.requested());
  EXPECT_EQ(client->Get("/api/state")->status, 200);
  EXPECT_EQ(postJson("/api/stop?token=secret", "")->status, 200);
  EXPECT_TRUE(stop.requested());
}

TEST_F(ConsoleServerTest, RecordingWritesEveryFrameRawAndAsAShareableOverlayVideo) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "ferro_console_record";
  std::filesystem::remove_all(dir);
  ConsoleSettings s;
  s.record_dir = dir.string();
  FrameRing ring(8, rig.camera.width_px, rig.camera.height_px);
  RunInfo info;
  info.duration_s = 1.0;
  server = std::make_unique<ConsoleServer>(rig, s, info, live, inbox, outbox, stop, factory, ring);
  server->start();
  client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
  ASSERT_EQ(postJson("/api/record", R"({"on": true})")->status, 200);
  constexpr int kFrames = 20;
  for (int k = 0; k < kFrames; ++k) {
    LiveSnapshot* slot = nullptr;
    for (int i = 0; i < 1000 && (slot = ring.slotToFill()) == nullptr; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));  // the writer catches up
    }
    ASSERT_NE(slot, nullptr);
    slot->cycle = k;
    slot->has_frame = true;
    slot->frame.setTo(cv::Scalar(10 * k, 100, 200));
    ring.commit();
  }
  for (int i = 0;
       i < 500 && json::parse(server->stateJson()).value("recording", json::object()).value("frames", 0) < kFrames;
       ++i) {
    live.back().cycle = 100 + i;
    live.publish();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(json::parse(server->stateJson())["recording"]["frames"], kFrames);
  ASSERT_EQ(postJson("/api/record", R"({"on": false})")->status, 200);
  server->stop();
  cv::VideoCapture raw((dir / "raw.mkv").string());
  ASSERT_TRUE(raw.isOpened());
  int read_back = 0;
  cv::Mat frame;
  while (raw.read(frame)) ++read_back;
  EXPECT_EQ(read_back, kFrames);
  EXPECT_GT(std::filesystem::file_size(dir / "overlay.avi"), 0u);
}

TEST_F(ConsoleServerTest, RecordingWithoutAFolderIsRefused) {
  start();
  auto r = postJson("/api/record", R"({"on": true})");
  EXPECT_EQ(r->status, 409);
  EXPECT_NE(r->body.find("no folder"), std::string::npos);
}

TEST_F(ConsoleServerTest, AnotherAddressWithoutATokenGetsOneMadeUp) {
  ConsoleSettings s;
  s.host = "0.0.0.0";
  start(s);
  EXPECT_EQ(server->token().size(), 32u);
}

TEST(ConsoleAddressTest, HostAndPortAreParsedAndNonsenseRefused) {
  ConsoleSettings s;
  parseConsoleAddress("8080", s);
  EXPECT_EQ(s.host, "127.0.0.1");
  EXPECT_EQ(s.port, 8080);
  parseConsoleAddress("0.0.0.0:9000", s);
  EXPECT_EQ(s.host, "0.0.0.0");
  EXPECT_EQ(s.port, 9000);
  for (const char* bad : {"", "host:", ":80", "99999", "80a", "a:b"}) {
    EXPECT_THROW(parseConsoleAddress(bad, s), std::invalid_argument) << bad;
  }
  EXPECT_TRUE(isLoopback("127.0.0.1"));
  EXPECT_TRUE(isLoopback("::1"));
  EXPECT_FALSE(isLoopback("0.0.0.0"));
}

}  // namespace
}  // namespace ferro::console
