// `ferro rig` end to end against `ferro dsp-emulator` on a pseudo-terminal and a video that
// `ferro sim --video` recorded: the same log.csv and summary.json as the simulation; a dead
// link, injected faults and SIGINT each end the run with the coils commanded to zero, and the
// record complete up to that last command.

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/child_process.hpp"
#include "app/emulator_process.hpp"
#include "app/test_support.hpp"
#include "ferro/hardware/video_recorder.hpp"
// After Eigen: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's parameter names.
#include <httplib.h>

namespace ferro::app {
namespace {

using testing::contains;

using testing::ChildProcess;
using testing::commandRows;
using testing::Emulator;
using testing::lines;
using testing::LogRow;
using testing::runFerro;

/// Generous link and camera timing: a test machine busy with other tests must not look like a
/// dead link, nor like a camera whose frames come too late (it decodes the video slowly).
const std::vector<std::string> kPatientRig = {"--reply-timeout-ms", "50",  "--watchdog-ms", "1000",
                                              "--max-frame-age-ms", "5000"};
constexpr double kProcessTimeoutS = 20.0;

nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

LogRow lastRow(const std::vector<std::string>& log) {
  return LogRow{splitCsvLine(log.front()), splitCsvLine(log.back())};
}

class RigCliTest : public ::testing::Test {
 protected:
  void prepare(const std::string& name, double duration_s) {
    dir_ = testing::freshDir("rig_cli_" + name);
    scenario_ = testing::writeShortCircle(dir_, "rig-cli", duration_s);
    video_ = (dir_ / "frames.avi").string();
    const auto sim =
        runFerro("sim " + scenario_ + " --controller pid --out " + (dir_ / "sim").string() + " --video " + video_);
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
  }
  /// A run on the real coils says --yes unless `extra` holds the run's own choice.
  std::vector<std::string> rigArgs(const std::string& port, const std::string& out,
                                   const std::vector<std::string>& extra = {"--yes"}) const {
    std::vector<std::string> args = {"rig",  scenario_, "--controller", "pid",   "--camera",
                                     video_, "--port",  port,           "--out", (dir_ / out).string()};
    args.insert(args.end(), kPatientRig.begin(), kPatientRig.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  testing::ProcessResult rig(const std::string& port, const std::string& out,
                             const std::vector<std::string>& extra = {"--yes"},
                             const std::string& stdin_path = "/dev/null") const {
    ChildProcess process(rigArgs(port, out, extra), stdin_path);
    testing::ProcessResult r;
    r.output = process.readAll(kProcessTimeoutS);
    r.exit_code = process.wait(kProcessTimeoutS);
    return r;
  }

  std::filesystem::path dir_;
  std::string scenario_;
  std::string video_;
};

TEST_F(RigCliTest, RunsEndToEndAndWritesTheSameFilesAsTheSimulation) {
  prepare("end_to_end", 1.0);
  Emulator emulator({"--log", (dir_ / "commands.csv").string()});
  ASSERT_FALSE(emulator.path().empty());
  const auto r = rig(emulator.path(), "rig");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const auto sim_log = lines(dir_ / "sim" / "log.csv");
  const auto rig_log = lines(dir_ / "rig" / "log.csv");
  EXPECT_EQ(rig_log.front(), sim_log.front());
  EXPECT_EQ(lines(dir_ / "rig" / "tracks.csv").size(), rig_log.size());
  const nlohmann::json sim = readJson(dir_ / "sim" / "summary.json");
  const nlohmann::json rig = readJson(dir_ / "rig" / "summary.json");
  for (const auto& item : sim.items()) EXPECT_TRUE(rig.contains(item.key())) << item.key();
  EXPECT_EQ(rig.size(), sim.size());
  EXPECT_EQ(rig["stop"], "completed");
  // The rig's budget is the wall clock, whatever the simulation used.
  EXPECT_EQ(sim["budget"]["mode"], "virtual");
  EXPECT_EQ(rig["budget"]["mode"], "wall");
  EXPECT_TRUE(contains(rig["provenance"]["command"].get<std::string>(), "ferro rig ")) << rig["provenance"];
  // The loop's thread under SCHED_FIFO at the default priority where permitted (root here), and
  // where not, a warning and the reason in the summary.
  const std::string scheduling = rig["provenance"]["loop_scheduling"].get<std::string>();
  if (scheduling.rfind("SCHED_FIFO", 0) == 0) {
    EXPECT_EQ(scheduling, "SCHED_FIFO 49");
    EXPECT_FALSE(contains(r.output, "warning: the loop runs at normal priority")) << r.output;
  } else {
    EXPECT_TRUE(contains(scheduling, "SCHED_FIFO 49 refused")) << scheduling;
    EXPECT_TRUE(contains(r.output, "warning: the loop runs at normal priority")) << r.output;
  }
  EXPECT_TRUE(contains(r.output, "loop (" + scheduling + ")")) << r.output;
  // On a machine too busy to decode the video at 50 fps the loop overruns, and the deadlines
  // that passed meanwhile are skipped, not run back to back: every cycle run is logged, and
  // the run and skipped cycles make up the schedule.
  const int ran = rig["cycles"].get<int>();
  const int skipped = rig["skipped_cycles"].get<int>();
  EXPECT_EQ(ran + skipped, 50);
  EXPECT_EQ(rig_log.size(), static_cast<std::size_t>(ran) + 1);
  if (skipped == 0) {
    EXPECT_EQ(rig_log.size(), sim_log.size());
    EXPECT_TRUE(contains(r.output, "ran all 50 cycles")) << r.output;
  } else {
    EXPECT_TRUE(contains(r.output, "deadline")) << r.output;
  }
  EXPECT_EQ(rig["link"]["commands"], ran + 2);  // the greeting and the closing zero
  EXPECT_EQ(rig["link"]["missing_replies"], 0);
  EXPECT_EQ(rig["tracker_lost_cycles"], 0);
  // The video shows the simulated run; tracked, it has the simulation's errors.
  EXPECT_NEAR(rig["droplet_error_mm"]["rms"].get<double>(), sim["droplet_error_mm"]["rms"].get<double>(), 0.05);

  const std::string stopped = emulator.stop();
  EXPECT_EQ(emulator.exitCode(), 0) << stopped;
  EXPECT_TRUE(contains(stopped, "coils at zero")) << stopped;
  const auto commands = lines(dir_ / "commands.csv");
  ASSERT_EQ(commands.size(), static_cast<std::size_t>(ran) + 3);  // header, greeting, cycles, the closing zero
  EXPECT_EQ(commands.back().substr(commands.back().find(',', commands.back().find(',') + 1)), ",0,0,0,0,0,0");
}

TEST_F(RigCliTest, ADeadLinkExitsOneWithZeroCurrentsLoggedLast) {
  prepare("dead_link", 1.0);
  Emulator emulator({"--stop-after", "20"});  // the greeting and 19 cycles, then silence
  const auto r = rig(emulator.path(), "rig");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "link_dead")) << r.output;
  EXPECT_TRUE(contains(r.output, "coils commanded to zero")) << r.output;

  const auto log = lines(dir_ / "rig" / "log.csv");
  ASSERT_GE(log.size(), 2u);
  const LogRow last = lastRow(log);
  EXPECT_EQ(last["stop"], "link_dead");
  EXPECT_TRUE(last.currentsAreZero()) << log.back();
  EXPECT_LE(log.size(), 1u + 19u + 2u) << "safe within two cycles of the first missing reply";
  const nlohmann::json summary = readJson(dir_ / "rig" / "summary.json");
  EXPECT_EQ(summary["stop"], "link_dead");
  EXPECT_EQ(summary["cycles"], static_cast<int>(log.size()) - 1);
  emulator.stop();
}

TEST_F(RigCliTest, InjectedFaultsStopTheRigWithinTwoCycles) {
  prepare("faults", 1.0);
  struct Case {
    const char* name;
    std::vector<std::string> emulator;
    const char* stop;
  };
  // Commands 1..11 (the greeting and cycles 0..9) are answered faithfully.
  for (const Case& c : {Case{"drop", {"--faults-after", "11", "--drop", "1"}, "link_dead"},
                        Case{"corrupt", {"--faults-after", "11", "--corrupt", "1"}, "link_dead"},
                        Case{"delay", {"--faults-after", "11", "--delay-ms", "120"}, "link_dead"},
                        Case{"overcurrent", {"--overcurrent-after", "11"}, "driver_fault"}}) {
    Emulator emulator(c.emulator);
    const auto r = rig(emulator.path(), c.name);
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "coils commanded to zero")) << c.name << ": " << r.output;
    const auto log = lines(dir_ / c.name / "log.csv");
    ASSERT_GE(log.size(), 2u) << c.name;
    const LogRow last = lastRow(log);
    EXPECT_EQ(last["stop"], c.stop) << c.name;
    EXPECT_TRUE(last.currentsAreZero()) << c.name << ": " << log.back();
    // Rows 0..9 had their replies; the fault shows at row 10 and stops the loop by row 11.
    const int stop_row = static_cast<int>(log.size()) - 2;
    EXPECT_GE(stop_row, 10) << c.name << ": " << r.output;
    EXPECT_LE(stop_row, 11) << c.name << ": " << r.output;
    emulator.stop();
  }
}

TEST_F(RigCliTest, SigintLeavesTheCoilsCommandedToZeroAndTheLogComplete) {
  prepare("sigint", 4.0);
  Emulator emulator({"--log", (dir_ / "commands.csv").string()});
  ChildProcess rig(rigArgs(emulator.path(), "rig"));
  const std::filesystem::path log_path = dir_ / "rig" / "log.csv";
  for (int i = 0; i < 1000 && (!std::filesystem::exists(log_path) || lines(log_path).size() < 30); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  rig.signal(SIGINT);
  const std::string output = rig.readAll(kProcessTimeoutS);
  EXPECT_EQ(rig.wait(kProcessTimeoutS), 1) << output;
  EXPECT_TRUE(contains(output, "stopped by SIGINT")) << output;

  const auto log = lines(log_path);
  ASSERT_GE(log.size(), 31u);
  const std::size_t columns = splitCsvLine(log.front()).size();
  double previous_t = -1.0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    ASSERT_EQ(splitCsvLine(log[i]).size(), columns) << "row " << i << ": " << log[i];
    const double t = std::stod(splitCsvLine(log[i])[0]);
    EXPECT_GT(t, previous_t) << "row " << i;
    previous_t = t;
  }
  const LogRow last = lastRow(log);
  EXPECT_EQ(last["stop"], "signal");
  EXPECT_TRUE(last.currentsAreZero()) << log.back();
  const nlohmann::json summary = readJson(dir_ / "rig" / "summary.json");
  EXPECT_EQ(summary["stop"], "signal");
  EXPECT_EQ(summary["cycles"], static_cast<int>(log.size()) - 1);

  const std::string stopped = emulator.stop();
  EXPECT_TRUE(contains(stopped, "coils at zero")) << stopped;
  const auto commands = lines(dir_ / "commands.csv");
  EXPECT_EQ(commands.back().substr(commands.back().find(',', commands.back().find(',') + 1)), ",0,0,0,0,0,0");
}

TEST_F(RigCliTest, ADryRunSendsOnlyZerosAndLogsWhatTheControllerCommanded) {
  prepare("dry_run", 1.0);
  Emulator emulator({"--log", (dir_ / "commands.csv").string()});
  // No --yes and no terminal: a dry run drives nothing, so nobody is asked.
  const auto r = rig(emulator.path(), "rig", {"--dry-run"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  emulator.stop();

  const auto commands = commandRows((dir_ / "commands.csv").string());
  const nlohmann::json summary = readJson(dir_ / "rig" / "summary.json");
  ASSERT_EQ(commands.size(), static_cast<std::size_t>(summary["cycles"].get<int>()) + 2);
  int enabled = 0;
  for (const auto& row : commands) {
    ASSERT_EQ(row.size(), 8u);
    enabled += row[2] == "1" ? 1 : 0;
    for (std::size_t i = 3; i < 8; ++i) EXPECT_EQ(row[i], "0") << "the DSP was sent a current";
  }
  // The link ran as in a real run: every cycle an enabled command, answered.
  EXPECT_EQ(enabled, summary["cycles"].get<int>());
  EXPECT_EQ(summary["link"]["missing_replies"], 0);
  EXPECT_EQ(summary["dry_run"], true);
  EXPECT_EQ(summary["stop"], "completed");
  EXPECT_EQ(summary["max_abs_current_a"], 0.0);

  const auto log = lines(dir_ / "rig" / "log.csv");
  const std::vector<std::string> header = splitCsvLine(log.front());
  double largest_commanded = 0.0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    const LogRow row{header, splitCsvLine(log[i])};
    EXPECT_TRUE(row.currentsAreZero()) << log[i];
    for (const char* c : {"cmd_i1_a", "cmd_i2_a", "cmd_i3_a", "cmd_i4_a", "cmd_i5_a"}) {
      largest_commanded = std::max(largest_commanded, std::abs(std::stod(row[c])));
    }
  }
  EXPECT_GT(largest_commanded, 0.5) << "the controller commanded currents that were not sent";
}

TEST_F(RigCliTest, ARunOnTheCoilsWithoutATerminalOrYesIsRefusedBeforeAnythingIsSent) {
  prepare("no_yes", 0.5);
  Emulator emulator({"--log", (dir_ / "commands.csv").string()});
  const auto r = rig(emulator.path(), "rig", {});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "standard input is not a terminal")) << r.output;
  EXPECT_TRUE(contains(r.output, "--yes")) << r.output;
  EXPECT_TRUE(contains(r.output, emulator.path())) << r.output;
  emulator.stop();
  EXPECT_TRUE(commandRows((dir_ / "commands.csv").string()).empty()) << "not even the greeting";
  EXPECT_FALSE(std::filesystem::exists(dir_ / "rig" / "log.csv"));
}

/// A pseudo-terminal for a child's standard input: the child is asked as an operator would be.
class Terminal {
 public:
  Terminal() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    char name[128] = {};
    if (master_ >= 0 && ::grantpt(master_) == 0 && ::unlockpt(master_) == 0) ::ptsname_r(master_, name, sizeof name);
    path_ = name;
  }
  ~Terminal() {
    if (master_ >= 0) ::close(master_);
  }
  const std::string& path() const { return path_; }
  void type(const std::string& text) {
    ASSERT_EQ(::write(master_, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }

 private:
  int master_ = -1;
  std::string path_;
};

TEST_F(RigCliTest, OnATerminalTheOperatorIsAskedAndOnlyYesDrivesTheCoils) {
  prepare("asked", 0.5);
  for (const char* answer : {"no", "yes"}) {
    Emulator emulator({"--log", (dir_ / "commands.csv").string()});
    Terminal terminal;
    ASSERT_FALSE(terminal.path().empty());
    ChildProcess process(rigArgs(emulator.path(), answer, {}), terminal.path());
    std::string seen;
    // The question has no newline: read what comes until it shows.
    for (int i = 0; i < 200 && !contains(seen, "Type yes"); ++i) {
      seen += process.readAll(0.05);
    }
    ASSERT_TRUE(contains(seen, "about to drive the coils on " + emulator.path())) << seen;
    terminal.type(std::string(answer) + "\n");
    const std::string output = seen + process.readAll(kProcessTimeoutS);
    const int exit_code = process.wait(kProcessTimeoutS);
    emulator.stop();
    const auto commands = commandRows((dir_ / "commands.csv").string());
    if (std::string(answer) == "no") {
      EXPECT_EQ(exit_code, 1) << output;
      EXPECT_TRUE(contains(output, "not confirmed")) << output;
      EXPECT_TRUE(commands.empty());
    } else {
      EXPECT_EQ(exit_code, 0) << output;
      const bool drove = std::any_of(commands.begin(), commands.end(), [](const std::vector<std::string>& row) {
        return row[2] == "1" && (row[3] != "0" || row[4] != "0" || row[5] != "0" || row[6] != "0" || row[7] != "0");
      });
      EXPECT_TRUE(drove) << "an enabled command with current";
    }
  }
}

TEST_F(RigCliTest, TheConsolesStopEndsTheRunWithStopOperatorTheCoilsAtZeroAndExitZero) {
  prepare("console", 6.0);
  Emulator emulator({"--log", (dir_ / "commands.csv").string()});
  std::vector<std::string> args = rigArgs(emulator.path(), "rig");
  args.insert(args.end(), {"--console", "127.0.0.1:0"});
  ChildProcess rig(args);
  std::string line;
  ASSERT_TRUE(rig.readLine(line, kProcessTimeoutS));
  const std::string prefix = "console: http://127.0.0.1:";
  ASSERT_EQ(line.rfind(prefix, 0), 0u) << line;
  httplib::Client console("127.0.0.1", std::stoi(line.substr(prefix.size())));
  console.set_read_timeout(5, 0);
  nlohmann::json state;
  for (int i = 0; i < 500; ++i) {
    auto r = console.Get("/api/state");
    if (r && r->status == 200 && nlohmann::json::parse(r->body).value("cycle", -1L) >= 20) {
      state = nlohmann::json::parse(r->body);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(state.is_null()) << "the console never showed cycle 20";
  EXPECT_EQ(state["controller"], "pid");
  EXPECT_GT(state["link"]["commands"].get<int>(), 0);
  auto stopped = console.Post("/api/stop", "{}", "application/json");
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->status, 200);
  const std::string output = rig.readAll(kProcessTimeoutS);
  EXPECT_EQ(rig.wait(kProcessTimeoutS), 0) << output;
  EXPECT_TRUE(contains(output, "stopped by the operator")) << output;
  const LogRow last = lastRow(lines(dir_ / "rig" / "log.csv"));
  EXPECT_EQ(last["stop"], "operator");
  EXPECT_TRUE(last.currentsAreZero());
  EXPECT_EQ(readJson(dir_ / "rig" / "summary.json")["stop"], "operator");
  emulator.stop();
  const auto commands = lines(dir_ / "commands.csv");
  EXPECT_EQ(commands.back().substr(commands.back().find(',', commands.back().find(',') + 1)), ",0,0,0,0,0,0");
}

TEST(RigCliBadInputTest, BadCamerasAndOptionsExitTwoBeforeWritingAnything) {
  const auto dir = testing::freshDir("rig_cli_bad");
  const std::string scenario = std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-none.yaml";
  {
    hardware::VideoRecorder small((dir / "small.avi").string(), 50.0, cv::Size(64, 48));
    small.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(128)));
  }
  const std::string out = " --yes --out " + (dir / "out").string();
  const auto wrong_size =
      runFerro("rig " + scenario + " --camera " + (dir / "small.avi").string() + " --port /dev/null" + out);
  EXPECT_EQ(wrong_size.exit_code, 2);
  EXPECT_TRUE(contains(wrong_size.output, "64x48")) << wrong_size.output;
  const auto no_camera = runFerro("rig " + scenario + " --camera /nonexistent/cam.avi --port /dev/null" + out);
  EXPECT_EQ(no_camera.exit_code, 2);
  EXPECT_TRUE(contains(no_camera.output, "/nonexistent/cam.avi")) << no_camera.output;
  EXPECT_EQ(runFerro("rig " + scenario + " --camera 0" + out).exit_code, 2);  // no --port
  EXPECT_EQ(runFerro("rig " + scenario + " --camera 0 --port /dev/null --controller magic" + out).exit_code, 2);
  EXPECT_EQ(runFerro("dsp-emulator --drop 2").exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "log.csv"));
}

TEST(RigCliBadInputTest, BadPortsAreBadInputAndASilentDspIsARuntimeFault) {
  const auto dir = testing::freshDir("rig_cli_ports");
  const std::string scenario = testing::writeFile(dir / "s.yaml", R"(name: rig-ports
duration_s: 0.2
task: {kind: track, path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}}
initial: {droplet_mm: [13.2, 0]}
)");
  const std::string video = (dir / "frames.avi").string();
  ASSERT_EQ(
      runFerro("sim " + scenario + " --controller pid --out " + (dir / "sim").string() + " --video " + video).exit_code,
      0);
  const std::string rig =
      "rig " + scenario + " --yes --controller pid --camera " + video + " --out " + (dir / "out").string() + " --port ";
  const auto missing = runFerro(rig + "/nonexistent/ttyS9");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(contains(missing.output, "/nonexistent/ttyS9")) << missing.output;
  const auto not_tty = runFerro(rig + "/dev/null");
  EXPECT_EQ(not_tty.exit_code, 2);
  EXPECT_TRUE(contains(not_tty.output, "not a serial port")) << not_tty.output;
  EXPECT_EQ(runFerro(rig + "/dev/null --baud 1234").exit_code, 2);
  Emulator hung({"--stop-after", "0"});
  const auto silent = runFerro(rig + hung.path());
  EXPECT_EQ(silent.exit_code, 1);
  EXPECT_TRUE(contains(silent.output, "does not answer")) << silent.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "log.csv"));
  hung.stop();
}

TEST(RigCliBadInputTest, HelpNamesTheRigCommandsAndTheirOptions) {
  const auto all = runFerro("--help");
  EXPECT_TRUE(contains(all.output, "rig")) << all.output;
  EXPECT_TRUE(contains(all.output, "dsp-emulator")) << all.output;
  const auto rig = runFerro("rig --help");
  EXPECT_EQ(rig.exit_code, 0);
  for (const char* option : {"--camera", "--port", "--controller", "--out", "--baud"}) {
    EXPECT_TRUE(contains(rig.output, option)) << option;
  }
  const auto emulator = runFerro("dsp-emulator --help");
  EXPECT_EQ(emulator.exit_code, 0);
  for (const char* option : {"--drop", "--corrupt", "--delay-ms", "--stop-after", "--overcurrent-after"}) {
    EXPECT_TRUE(contains(emulator.output, option)) << option;
  }
}

}  // namespace
}  // namespace ferro::app
