// A simulated run is a function of its inputs (issue: reproducible simulation): with the
// default virtual budget the same scenario and seed give the same log.csv and summary.json on
// a quiet machine and on one whose cores are all busy; only the timing columns and keys (what
// the wall clock measured) differ. The wall-clock budget still runs, and says so.

#include <csignal>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "app/test_support.hpp"

namespace ferro::app {
namespace {

using nlohmann::json;

/// Past the rig's reach, the NMPC's solves run into their budget: what they reach decides the
/// run, so a budget that depended on the machine would show here first.
constexpr const char* kFastCircle = R"(name: repro-fast-circle
duration_s: 3
settle_s: 1
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 1.6}
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 3, camera_noise_mm: 0.05, latency_cycles: 1}
)";

/// Columns and keys measured on the wall clock.
bool isTiming(const std::string& name) {
  const auto ends = [&](const std::string& tail) {
    return name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
  };
  return (ends("_ms") && name != "virtual_ms") || name == "overrun" || name == "deadline_misses" || name == "overruns";
}

/// The log with its timing columns removed, row by row.
std::vector<std::string> untimedLog(const std::filesystem::path& file) {
  const std::vector<std::string> rows = testing::lines(file);
  const std::vector<std::string> header = splitCsvLine(rows.at(0));
  std::vector<std::string> out;
  for (const std::string& row : rows) {
    const std::vector<std::string> cells = splitCsvLine(row);
    std::string kept;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!isTiming(header.at(c))) kept += cells[c] + ",";
    }
    out.push_back(kept);
  }
  return out;
}

/// The summary without what the wall clock measured, the load and the command line.
json untimedSummary(json s) {
  s.erase("provenance");
  for (auto it = s.begin(); it != s.end();) it = isTiming(it.key()) ? s.erase(it) : std::next(it);
  return s;
}

/// Child processes that keep every core busy until destroyed.
class BusyCores {
 public:
  explicit BusyCores(int count) {
    for (int i = 0; i < count; ++i) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        for (volatile unsigned long spin = 0;; spin = spin + 1) {
        }
      }
      pids_.push_back(pid);
    }
  }
  ~BusyCores() {
    for (pid_t pid : pids_) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }

 private:
  std::vector<pid_t> pids_;
};

TEST(ReproducibilityTest, TheVirtualBudgetGivesTheSameRunOnAQuietAndOnABusyMachine) {
  const std::filesystem::path dir = testing::freshDir("repro_virtual");
  const std::string scenario = testing::writeFile(dir / "s.yaml", kFastCircle);
  const testing::ProcessResult quiet = testing::runFerro("sim " + scenario + " --out " + (dir / "quiet").string());
  ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
  testing::ProcessResult busy;
  {
    const BusyCores cores(2 * static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN))));
    busy = testing::runFerro("sim " + scenario + " --budget virtual --out " + (dir / "busy").string());
  }
  ASSERT_EQ(busy.exit_code, 0) << busy.output;

  const std::vector<std::string> a = untimedLog(dir / "quiet" / "log.csv");
  const std::vector<std::string> b = untimedLog(dir / "busy" / "log.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "log.csv row " << i;
  const json quiet_summary = json::parse(std::ifstream(dir / "quiet" / "summary.json"));
  const json busy_summary = json::parse(std::ifstream(dir / "busy" / "summary.json"));
  EXPECT_EQ(untimedSummary(quiet_summary), untimedSummary(busy_summary));
  // Under load the same work took longer on the wall clock: the comparison was not vacuous.
  EXPECT_GT(busy_summary["solve_ms"]["p50"].get<double>(), quiet_summary["solve_ms"]["p50"].get<double>());
  EXPECT_EQ(quiet_summary["budget"]["mode"], "virtual");
  EXPECT_TRUE(quiet_summary["budget"]["work_cost_us"]["iteration_us"].is_number());
}

TEST(ReproducibilityTest, TheWallClockBudgetRunsAndSaysSo) {
  const std::filesystem::path dir = testing::freshDir("repro_wall");
  const std::string scenario = testing::writeShortCircle(dir, "wall", 1.5);
  const testing::ProcessResult run =
      testing::runFerro("sim " + scenario + " --budget wall --out " + (dir / "run").string());
  // How far each solve gets now depends on this machine's load: on a machine busy enough even
  // this slow circle may be lost (exit 1, tracking_lost), which is what the mode is documented
  // to do. It runs, and says which budget it used.
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.output;
  const json s = json::parse(std::ifstream(dir / "run" / "summary.json"));
  EXPECT_EQ(s["budget"]["mode"], "wall");
  EXPECT_FALSE(s["budget"].contains("work_cost_us"));
  EXPECT_EQ(s["provenance"]["budget"]["mode"], "wall");
  EXPECT_NE(testing::runFerro("sim " + scenario + " --budget fast --out " + (dir / "bad").string()).exit_code, 0);
}

TEST(ReproducibilityTest, EverySummaryTracesItsInputs) {
  const std::filesystem::path dir = testing::freshDir("repro_provenance");
  const std::string scenario = testing::writeShortCircle(dir, "provenance", 1.0);
  const std::string out = (dir / "run").string();
  ASSERT_EQ(testing::runFerro("sim " + scenario + " --controller pid --out " + out).exit_code, 0);
  const json p = json::parse(std::ifstream(dir / "run" / "summary.json"))["provenance"];
  for (const char* key :
       {"ferro_version", "command", "scenario_file", "scenario_sha256", "rig", "rig_sha256", "settings_sha256",
        "field_map", "budget", "load_average_start", "load_average_end", "plant_profile"}) {
    EXPECT_TRUE(p.contains(key)) << key;
  }
  EXPECT_EQ(p["scenario_file"], scenario);
  EXPECT_EQ(p["rig"], "paper");
  EXPECT_EQ(p["field_map"], "analytic");
  EXPECT_EQ(p["plant_profile"], "ideal");
  EXPECT_EQ(p["command"], "ferro sim " + scenario + " --controller pid --out " + out);
  EXPECT_EQ(p["scenario_sha256"].get<std::string>().size(), 64u);
  // A changed scenario file is a different input.
  std::ofstream(scenario, std::ios::app) << "# a comment\n";
  ASSERT_EQ(testing::runFerro("sim " + scenario + " --controller pid --out " + out).exit_code, 0);
  const json q = json::parse(std::ifstream(dir / "run" / "summary.json"))["provenance"];
  EXPECT_NE(q["scenario_sha256"], p["scenario_sha256"]);
  EXPECT_EQ(q["rig_sha256"], p["rig_sha256"]);
  const testing::ProcessResult version = testing::runFerro("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.output, p["ferro_version"].get<std::string>() + "\n");
}

}  // namespace
}  // namespace ferro::app
