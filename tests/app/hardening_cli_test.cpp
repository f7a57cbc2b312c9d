// Issue 18: bad inputs, arguments and outputs against the real `ferro`. Each test is one of
// the audit's reproductions; before the fix each one crashed, hung, wrote outside its folder,
// exited with the wrong code or reported a partial result as a success.

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "app/child_process.hpp"
#include "app/test_support.hpp"

namespace ferro::app {
namespace {

using testing::contains;

namespace fs = std::filesystem;
using testing::freshDir;
using testing::runFerro;
using testing::writeFile;

std::string paperScenario() { return std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-none.yaml"; }

/// A 2 s track scenario named `name` (any text, written as it is).
std::string shortScenario(const fs::path& dir, const std::string& file, const std::string& name,
                          const std::string& extra = "") {
  return writeFile(dir / file, "name: " + name + "\nduration_s: 2\n" + extra + R"(task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.4}
initial: {droplet_mm: [13.2, 0]}
)");
}

std::size_t entriesIn(const fs::path& dir) {
  std::size_t n = 0;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) ++n;
  return n;
}

// 1. Paths derived from file contents stay inside --out.

TEST(HardeningCliTest, AScenarioNameCannotEscapeTheStudyFolder) {
  const fs::path dir = freshDir("h_escape");
  fs::create_directories(dir / "victim");
  writeFile(dir / "victim" / "keep.txt", "precious");
  const std::string scenario = shortScenario(dir, "s.yaml", "../../../victim");
  const auto r =
      runFerro("study " + scenario + " --seeds 1 --no-camera --no-plots --out " + (dir / "runs" / "a").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "key 'name': expected a name of 1 to 64 letters")) << r.output;
  EXPECT_TRUE(fs::exists(dir / "victim" / "keep.txt"));
  EXPECT_FALSE(fs::exists(dir / "runs")) << "nothing is made before the scenarios are read";
}

TEST(HardeningCliTest, AStudyNeverDeletesThroughALinkOutOfItsFolder) {
  const fs::path dir = freshDir("h_link");
  fs::create_directories(dir / "elsewhere" / "nmpc-seed1");
  writeFile(dir / "elsewhere" / "nmpc-seed1" / "keep.txt", "precious");
  fs::create_directories(dir / "out" / "runs");
  fs::create_directory_symlink(dir / "elsewhere", dir / "out" / "runs" / "linked");
  const std::string scenario = shortScenario(dir, "s.yaml", "linked");
  const auto r = runFerro("study " + scenario + " --controllers nmpc --seeds 1 --no-camera --no-plots --out " +
                          (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "outside the output folder")) << r.output;
  EXPECT_TRUE(fs::exists(dir / "elsewhere" / "nmpc-seed1" / "keep.txt"));
}

// 2. A finished run never loses its summary; the first write failure is the one reported.

TEST(HardeningCliTest, AFailedLogWriteIsReportedNamingTheLog) {
  const fs::path dir = freshDir("h_full");
  fs::create_directories(dir / "out");
  fs::create_symlink("/dev/full", dir / "out" / "log.csv");  // every write: ENOSPC
  const auto r =
      runFerro("sim " + shortScenario(dir, "s.yaml", "full") + " --no-camera --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "log.csv: cannot write the log: No space left on device")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

TEST(HardeningCliTest, ASummaryThatCannotBeWrittenLeavesNoTruncatedFile) {
  const fs::path dir = freshDir("h_summary");
  fs::create_directories(dir / "out" / "summary.json.partial");  // the temporary file cannot be made
  writeFile(dir / "out" / "summary.json", "{\"stop\": \"completed\", \"old\": true}\n");
  const auto r =
      runFerro("sim " + shortScenario(dir, "s.yaml", "summary") + " --no-camera --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "summary.json.partial: cannot write the summary")) << r.output;
  // The old summary is gone with the run that replaced its log, never half-written.
  std::ifstream in(dir / "out" / "summary.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(text.empty() || contains(text, "\"old\": true")) << text;
}

// 3. Bounds checked before any work.

TEST(HardeningCliTest, HugeCountsAreRefusedAtOnce) {
  const fs::path dir = freshDir("h_bounds");
  const std::string csv = (dir / "m.csv").string();
  ASSERT_EQ(runFerro("measure-field --out " + csv).exit_code, 0);
  const struct {
    std::string args, expected;
  } cases[] = {
      {"study " + paperScenario() + " --seeds 2147483647 --out " + (dir / "st").string(), "more than 10000 runs"},
      {"measure-field --out " + (dir / "x.csv").string() + " --step-mm 1e-9", "more than 40000 points"},
      {"measure-field --out " + (dir / "x.csv").string() + " --random-points 40001", "must be 1 to 40000"},
      {"calibrate " + csv + " --out " + (dir / "f.yaml").string() + " --knot-spacing-mm 1e-6",
       "knot cells; at most 10000 are fitted"},
  };
  for (const auto& c : cases) {
    const auto r = runFerro(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, c.expected)) << c.args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "st"));
  std::ofstream(csv, std::ios::app) << "5000,5000,1,2.5,1,1\n";
  const auto far = runFerro("calibrate " + csv + " --out " + (dir / "f.yaml").string());
  EXPECT_EQ(far.exit_code, 2) << far.output;
  EXPECT_TRUE(contains(far.output, "expected positions within 1000 mm of the centre, got (5000, 5000) mm"))
      << far.output;
}

TEST(HardeningCliTest, AHugeCameraIsRefused) {
  const fs::path dir = freshDir("h_camera");
  std::ifstream in(std::string(FERRO_SOURCE_DIR) + "/config/rig-paper.yaml");
  std::string rig((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key : {"width_px: ", "height_px: "}) {
    const auto at = rig.find(key) + std::string(key).size();
    rig.replace(at, rig.find_first_of(" \n", at) - at, "16384");
  }
  const std::string file = writeFile(dir / "rig.yaml", rig);
  const auto r = runFerro("measure-field --rig " + file + " --out " + (dir / "m.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "key 'camera.height_px': expected at most 4194304 pixels per frame")) << r.output;
}

// 4. A partial result is not a success.

TEST(HardeningCliTest, AVideoCutShortOrDamagedFailsTracking) {
  const fs::path dir = freshDir("h_video");
  const std::string video = (dir / "v.avi").string();
  const auto sim = runFerro("sim " + shortScenario(dir, "s.yaml", "video") + " --out " + (dir / "run").string() +
                            " --video " + video);
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto size = fs::file_size(video);
  fs::copy_file(video, dir / "half.avi");
  fs::resize_file(dir / "half.avi", size / 2);
  const auto half = runFerro("track " + (dir / "half.avi").string() + " --out " + (dir / "t.csv").string());
  EXPECT_EQ(half.exit_code, 2) << half.output;
  EXPECT_TRUE(contains(half.output, "of the 100 frames its container announces")) << half.output;

  // Overwrite most of every frame's data with noise: frames decode, the droplet is not in them.
  fs::copy_file(video, dir / "bad.avi");
  {
    std::fstream f(dir / "bad.avi", std::ios::in | std::ios::out | std::ios::binary);
    unsigned state = 7;
    for (std::uintmax_t at = 8192; at + 64 < size; at += 2048) {
      f.seekp(static_cast<std::streamoff>(at));
      for (int i = 0; i < 64; ++i) f.put(static_cast<char>((state = state * 1103515245u + 12345u) >> 24));
    }
  }
  const auto bad = runFerro("track " + (dir / "bad.avi").string() + " --out " + (dir / "b.csv").string());
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  EXPECT_FALSE(contains(bad.output, "WARN")) << "the video libraries' own warnings stay quiet:\n" << bad.output;
}

TEST(HardeningCliTest, ConflictingOutputsAndUnwritableVideosWriteNothing) {
  const fs::path dir = freshDir("h_outputs");
  const std::string scenario = shortScenario(dir, "s.yaml", "outputs");
  const std::string video = (dir / "v.avi").string();
  const auto same =
      runFerro("sim " + scenario + " --out " + (dir / "a").string() + " --video " + video + " --overlay " + video);
  EXPECT_EQ(same.exit_code, 2) << same.output;
  EXPECT_TRUE(contains(same.output, "are the same file")) << same.output;
  const auto nowhere = runFerro("sim " + scenario + " --out " + (dir / "b").string() + " --video " +
                                (dir / "no" / "such" / "v.avi").string());
  EXPECT_EQ(nowhere.exit_code, 2) << nowhere.output;
  EXPECT_EQ(entriesIn(dir), 1u) << "only the scenario file: no header-only log, tracks or video";
}

// 5. Bad input exits 2 naming the file.

TEST(HardeningCliTest, ADirectoryGivenAsAFileExitsTwoNamingIt) {
  const fs::path dir = freshDir("h_dirs");
  const std::string scenario = shortScenario(dir, "s.yaml", "dirs");
  const std::string folder = (dir / "folder").string();
  fs::create_directories(folder);
  const std::string with_rig = shortScenario(dir, "r.yaml", "dirs", "rig: " + folder + "\n");
  const std::string out = " --no-camera --out " + (dir / "o").string();
  for (const std::string& args :
       {"sim " + folder + out, "sim " + with_rig + out, "sim " + scenario + " --settings " + folder + out,
        "calibrate " + folder + " --out " + (dir / "f.yaml").string()}) {
    const auto r = runFerro(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, folder + ": is a directory")) << args << "\n" << r.output;
  }
}

TEST(HardeningCliTest, AnOutputFolderThatIsAFileOrCannotBeMadeExitsTwo) {
  const fs::path dir = freshDir("h_out");
  const std::string scenario = shortScenario(dir, "s.yaml", "out");
  const std::string file = writeFile(dir / "afile", "x");
  const auto is_file = runFerro("sim " + scenario + " --no-camera --out " + file);
  EXPECT_EQ(is_file.exit_code, 2) << is_file.output;
  EXPECT_TRUE(contains(is_file.output, "exists and is not a folder")) << is_file.output;
  const auto under_file = runFerro("sim " + scenario + " --no-camera --out " + file + "/sub");
  EXPECT_EQ(under_file.exit_code, 2) << under_file.output;
  EXPECT_TRUE(contains(under_file.output, "cannot create the folder")) << under_file.output;
}

TEST(HardeningCliTest, IpoptPassThroughOptionsAreCheckedWhenRead) {
  const fs::path dir = freshDir("h_ipopt");
  const std::string scenario = shortScenario(dir, "s.yaml", "ipopt");
  const struct {
    std::string ipopt, key, expected;
  } cases[] = {
      {"{linear_solver: ma57}", "nmpc.ipopt.linear_solver", "use nmpc.linear_solver (ldl | mumps)"},
      {"{mu_strateg: adaptive}", "nmpc.ipopt.mu_strateg", "did you mean 'mu_strategy'?"},
      {"{max_soc: four}", "nmpc.ipopt.max_soc", "expected a whole number"},
      {"{mu_strategy: sometimes}", "nmpc.ipopt.mu_strategy", "expected one of monotone | adaptive"},
  };
  for (const auto& c : cases) {
    const std::string settings = writeFile(dir / "settings.yaml", "nmpc:\n  ipopt: " + c.ipopt + "\n");
    const auto r =
        runFerro("sim " + scenario + " --no-camera --settings " + settings + " --out " + (dir / "o").string());
    EXPECT_EQ(r.exit_code, 2) << c.ipopt << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, settings + ": key '" + c.key + "': ")) << r.output;
    EXPECT_TRUE(contains(r.output, c.expected)) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(HardeningCliTest, AHorizonThatDoesNotFitTheRigNamesTheSettingsKey) {
  const fs::path dir = freshDir("h_steps");
  const std::string settings = writeFile(dir / "settings.yaml", "nmpc:\n  steps_ms: [10, 20]\n");
  const auto r = runFerro("sim " + shortScenario(dir, "s.yaml", "steps") + " --no-camera --settings " + settings +
                          " --out " + (dir / "o").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, settings + ": key 'nmpc.steps_ms': the first step is 10 ms")) << r.output;
}

// 6. Nothing is silently accepted.

TEST(HardeningCliTest, SeedsOutsideTheirRangeAreRefused) {
  for (const char* seed : {"-1", "18446744073709551616", "2147483648", "1e3", "0x10"}) {
    const auto r = runFerro("sim " + paperScenario() + " --seed " + seed);
    EXPECT_EQ(r.exit_code, 2) << seed << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, "expected a whole number from 0 to 2147483647")) << r.output;
  }
}

// 7. Messages: the argument checks come first, and name what was wrong.

TEST(HardeningCliTest, ArgumentsAreCheckedBeforeAnyPortIsOpened) {
  for (const char* option : {"--watchdog-ms nan", "--reply-timeout-ms inf", "--max-frame-age-ms -1"}) {
    const auto r = runFerro("rig " + paperScenario() + " --camera /nonexistent.avi --port /nonexistent " + option);
    EXPECT_EQ(r.exit_code, 2) << option << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, "expected a finite number > 0")) << r.output;
    EXPECT_FALSE(contains(r.output, "/nonexistent")) << r.output;
  }
}

// 8. Interrupting a study reaches every child and is said in the report.

TEST(HardeningCliTest, SigintWhilePlottingStopsThePlotScriptAndSaysInterrupted) {
  const fs::path dir = freshDir("h_sigint");
  const std::string script =
      writeFile(dir / "slow_plot.py", "import time\nprint('plotting', flush=True)\ntime.sleep(60)\n");
  testing::ChildProcess study({"study", shortScenario(dir, "s.yaml", "sigint"), "--controllers", "pid", "--seeds", "1",
                               "--no-camera", "--plot-script", script, "--out", (dir / "st").string()});
  std::string line;
  while (study.readLine(line, 60.0) && !contains(line, "study [1/1]")) {
  }
  ASSERT_TRUE(contains(line, "study [1/1]")) << line;
  // The script has started once its log says so.
  const auto plotting = [&] {
    const std::vector<std::string> said = testing::lines(dir / "st" / "plots.log");
    return !said.empty() && said.front() == "plotting";
  };
  for (int i = 0; i < 400 && !plotting(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_TRUE(plotting());
  study.signal(SIGINT);
  EXPECT_EQ(study.wait(10.0), 1) << "the study waits for the plot script no longer than it takes to stop";
  std::ifstream in(dir / "st" / "report.md");
  std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(contains(report, "**Interrupted** by SIGINT")) << report;
}

}  // namespace
}  // namespace ferro::app
