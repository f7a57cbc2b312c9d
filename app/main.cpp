// ferro: the command-line program (design §8). Bad files and arguments exit 2 with one message
// naming the file, key and what was expected; runtime faults exit 1.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "ferro/app/bench_run.hpp"
#include "ferro/app/calibrate.hpp"
#include "ferro/app/controllers.hpp"
#include "ferro/app/dsp_emulator_command.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/app/measure_field.hpp"
#include "ferro/app/provenance.hpp"
#include "ferro/app/rig_run.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"
#include "ferro/app/study.hpp"
#include "ferro/app/summary_text.hpp"
#include "ferro/app/track_video.hpp"
#include "ferro/hardware/stop_signal.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/model/config_error.hpp"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitRuntimeFault = 1;

struct SimArgs {
  std::string scenario;
  std::string controller = "nmpc";
  std::optional<std::uint64_t> seed;
  std::string out;
  std::string settings;
  bool no_camera = false;
  std::string video;
  std::string overlay;
  ferro::mpc::BudgetMode budget = ferro::mpc::BudgetMode::kVirtual;
  std::optional<ferro::app::PlantProfile> profile;
  std::vector<std::string> snapshots;
};

/// The command line as typed, for summary.json's provenance.
std::string commandLine(int argc, char** argv) {
  std::string line = "ferro";
  for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
  return line;
}

/// --budget virtual|wall (ferro sim, ferro study).
void addBudgetOption(CLI::App* command, ferro::mpc::BudgetMode& mode) {
  command
      ->add_option_function<std::string>(
          "--budget",
          [&mode](const std::string& name) {
            mode = name == "wall" ? ferro::mpc::BudgetMode::kWall : ferro::mpc::BudgetMode::kVirtual;
          },
          "How the NMPC's solve budget is counted: virtual (the modelled cost of the solver's work: the "
          "same run on a quiet or a busy machine) or wall (the wall clock, as on the rig: results depend "
          "on the machine's load)")
      ->check(CLI::IsMember({"virtual", "wall"}))
      ->default_str("virtual");
}

/// --profile ideal|paper (ferro sim, ferro study): the simulated rig, replacing the scenario's
/// plant.profile.
void addProfileOption(CLI::App* command, std::optional<ferro::app::PlantProfile>& profile, const std::string& help) {
  command
      ->add_option_function<std::string>(
          "--profile", [&profile](const std::string& name) { profile = ferro::app::plantProfileFromName(name); },
          help)
      ->check(CLI::IsMember(ferro::app::plantProfileNames()));
}

int runSim(const SimArgs& args, const std::string& command_line) {
  ferro::app::Scenario scenario = ferro::app::loadScenario(args.scenario, args.profile);
  if (args.seed) scenario.plant.seed = *args.seed;
  ferro::app::SimulationOptions options;
  options.controller = args.controller;
  if (!args.settings.empty()) options.settings = ferro::app::loadControllerSettings(args.settings);
  options.settings.nmpc.budget_mode = args.budget;
  options.provenance = {command_line, args.settings};
  options.out_dir = args.out.empty() ? "runs/" + scenario.name + "-" + args.controller : args.out;
  options.camera = !args.no_camera;
  options.video_path = args.video;
  options.overlay_path = args.overlay;
  for (const std::string& snapshot : args.snapshots) options.snapshots.push_back(ferro::app::parseFrameSnapshot(snapshot));
  const ferro::hardware::StopSignal stop;
  options.stop = &stop;
  const nlohmann::json summary = ferro::app::runSimulation(scenario, options);
  std::printf("%s\n", ferro::app::describeSummary(summary).c_str());
  std::printf("wrote %s/log.csv and %s/summary.json\n", options.out_dir.c_str(), options.out_dir.c_str());
  if (summary["stop"] == "completed") return 0;
  std::cerr << "ferro sim: stopped early (" << summary["stop"].get<std::string>()
            << "): " << summary["stop_message"].get<std::string>() << "; coils commanded to zero\n";
  return kExitRuntimeFault;
}

/// A number within [lo, hi] that is finite: CLI11's own PositiveNumber and Range let "nan"
/// through (every comparison with NaN is false), and inf through the open ends.
CLI::Validator finiteIn(double lo, double hi, bool lo_open, const std::string& what) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0.0;
        const bool parsed = CLI::detail::lexical_cast(text, value);
        const bool ok = parsed && std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
        return ok ? std::string() : "expected " + what + ", got '" + text.substr(0, 40) + "'";
      },
      "NUMBER");
}
const CLI::Validator kPositive = finiteIn(0.0, std::numeric_limits<double>::max(), true, "a finite number > 0");
const CLI::Validator kNonNegative = finiteIn(0.0, std::numeric_limits<double>::max(), false, "a finite number >= 0");
CLI::Validator finiteRange(double lo, double hi) {
  std::ostringstream what;
  what << "a number in [" << lo << ", " << hi << "]";
  return finiteIn(lo, hi, false, what.str());
}

/// A seed: decimal digits only, at most bounds::kMaxSeed. CLI11 alone would read "-1" and
/// values past 2^64 as the largest unsigned number.
template <typename Seed>
CLI::Option* addSeedOption(CLI::App* command, const std::string& name, Seed& seed, const std::string& help) {
  CLI::Option* option = command->add_option_function<std::string>(
      name, [&seed](const std::string& text) { seed = std::stoull(text); }, help);
  option->check(CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string digits = std::to_string(ferro::app::bounds::kMaxSeed);
        const bool all_digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        const std::string trimmed = all_digits ? text.substr(std::min(text.find_first_not_of('0'), text.size() - 1)) : "";
        const bool in_range = all_digits && (trimmed.size() < digits.size() ||
                                             (trimmed.size() == digits.size() && trimmed <= digits));
        return in_range ? std::string() : "expected a whole number from 0 to " + digits + ", got '" + text.substr(0, 40) + "'";
      },
      "SEED"));
  return option;
}

/// An option given in edge units (mm, mT) and stored in SI: value * to_si. Help shows the default.
CLI::Option* addScaledOption(CLI::App* command, const std::string& name, double& si, double to_si,
                             const std::string& help) {
  std::ostringstream shown;
  shown << si / to_si;
  return command->add_option_function<double>(name, [&si, to_si](double v) { si = v * to_si; }, help)
      ->default_str(shown.str());
}

int runTrack(const ferro::app::TrackOptions& options) {
  const ferro::app::TrackOutcome outcome = ferro::app::trackVideo(options);
  std::printf("tracked %lld frames of %s (its container announces %lld), the droplet lost in %lld; wrote %s\n",
              static_cast<long long>(outcome.frames), options.video.c_str(), static_cast<long long>(outcome.announced),
              static_cast<long long>(outcome.lost), options.out.c_str());
  return 0;
}

struct RigArgs {
  std::string scenario;
  std::string settings;
  double reply_timeout_ms = 0.0;
  double watchdog_ms = 0.0;
  double max_frame_age_ms = 0.0;
  ferro::app::RigOptions options;
};

int runRig(RigArgs& args, const std::string& command_line) {
  const ferro::app::Scenario scenario = ferro::app::loadScenario(args.scenario);
  ferro::app::RigOptions& options = args.options;
  if (!args.settings.empty()) options.settings = ferro::app::loadControllerSettings(args.settings);
  // On the rig the wall clock is the constraint the budget stands for.
  options.settings.nmpc.budget_mode = ferro::mpc::BudgetMode::kWall;
  options.provenance = {command_line, args.settings};
  if (options.out_dir.empty()) options.out_dir = "runs/" + scenario.name + "-rig-" + options.controller;
  options.driver.reply_timeout_s = args.reply_timeout_ms * 1e-3;
  options.loop.watchdog_s = args.watchdog_ms * 1e-3;
  options.loop.max_frame_age_s = args.max_frame_age_ms * 1e-3;
  const ferro::hardware::StopSignal stop;
  options.stop = &stop;
  const ferro::app::RigOutcome outcome = ferro::app::runRig(scenario, options);
  std::printf("%s\n", ferro::app::describeSummary(outcome.summary).c_str());
  std::printf("%s\n", ferro::app::describeRigLoop(outcome.summary).c_str());
  std::printf("%s; wrote %s/log.csv and %s/summary.json\n", outcome.result.message.c_str(), options.out_dir.c_str(),
              options.out_dir.c_str());
  if (outcome.exitCode() == 0) return 0;
  std::cerr << "ferro rig: stopped (" << ferro::hardware::toString(outcome.result.reason)
            << "): " << outcome.result.message << "; coils commanded to zero\n";
  return outcome.exitCode();
}

struct BenchArgs {
  std::vector<std::string> scenarios;
  std::string json;
  std::string settings;
  bool check = false;
  bool no_camera = false;
  ferro::app::BenchOptions options;
};

int runBenchCommand(BenchArgs& args) {
  ferro::app::BenchOptions& options = args.options;
  options.scenario_files = args.scenarios.empty() ? ferro::app::paperScenarioFiles("scenarios") : args.scenarios;
  if (!args.settings.empty()) options.settings = ferro::app::loadControllerSettings(args.settings);
  options.camera = !args.no_camera;
  options.progress = &std::cerr;
  const ferro::hardware::StopSignal stop;
  options.stop = &stop;
  const nlohmann::json bench = ferro::app::runBench(options);
  std::printf("%s", ferro::app::benchTable(bench).c_str());
  if (!args.json.empty()) {
    std::ofstream out(args.json);
    out << bench.dump(2) << "\n";
    if (!out) throw std::runtime_error(args.json + ": cannot write the bench's JSON");
    std::printf("wrote %s\n", args.json.c_str());
  }
  if (stop.requested()) return kExitRuntimeFault;
  return args.check && !bench["check"]["passed"].get<bool>() ? kExitRuntimeFault : 0;
}

struct StudyArgs {
  std::vector<std::string> scenarios;
  std::string controllers = "nmpc,pid";
  bool no_camera = false;
  bool no_plots = false;
  ferro::app::StudyOptions options;
};

int runStudyCommand(StudyArgs& args, int argc, char** argv) {
  ferro::app::StudyOptions& options = args.options;
  options.scenario_files = args.scenarios.empty() ? ferro::app::studyScenarioFiles("scenarios") : args.scenarios;
  options.controllers.clear();
  std::stringstream names(args.controllers);
  for (std::string name; std::getline(names, name, ',');) options.controllers.push_back(name);
  options.camera = !args.no_camera;
  if (args.no_plots) options.plot_script.clear();
  options.ferro_binary = std::filesystem::read_symlink("/proc/self/exe").string();
  for (int i = 0; i < argc; ++i) options.command_line += (i == 0 ? "ferro" : std::string(" ") + argv[i]);
  options.progress = &std::cout;
  const ferro::hardware::StopSignal stop;
  options.stop = &stop;
  const ferro::app::StudyResult result = ferro::app::runStudy(options);
  const std::string plots =
      options.plot_script.empty() || !result.plot_problem.empty() ? "" : ", plots in " + options.out_dir + "/plots/";
  std::printf("wrote %s/report.md and %s/results.csv%s\n", options.out_dir.c_str(), options.out_dir.c_str(),
              plots.c_str());
  if (!result.plot_problem.empty()) std::cerr << "ferro study: " << result.plot_problem << "\n";
  if (stop.requested()) std::cerr << "ferro study: interrupted by " << stop.signalName() << "\n";
  if (result.failed() > 0) {
    std::cerr << "ferro study: " << result.failed() << " of " << result.runs.size()
              << " runs failed or did not run (see report.md)\n";
  }
  return stop.requested() || result.failed() > 0 || !result.plot_problem.empty() ? kExitRuntimeFault : 0;
}

}  // namespace

int main(int argc, char** argv) {
  ferro::hardware::quietVideoLibraries();
  CLI::App app{"ferro: control of a ferrofluid droplet robot with five planar electromagnets"};
  app.require_subcommand(1);
  app.set_version_flag("--version", ferro::app::ferroVersion(), "Print the version (git describe at build time)");

  SimArgs sim_args;
  CLI::App* sim = app.add_subcommand("sim", "Closed loop on the simulated rig; writes DIR/log.csv and DIR/summary.json");
  sim->add_option("scenario", sim_args.scenario, "Scenario file (YAML)")->required();
  sim->add_option("--controller", sim_args.controller, "Controller")
      ->check(CLI::IsMember(ferro::app::controllerNames()));
  addSeedOption(sim, "--seed", sim_args.seed, "Seed of the plant and camera noise (overrides plant.seed)");
  sim->add_option("--out", sim_args.out, "Output directory (default runs/<scenario>-<controller>)");
  sim->add_option("--settings", sim_args.settings, "Controller settings file (YAML; see config/controllers.yaml)");
  sim->add_flag("--no-camera", sim_args.no_camera,
                "Skip the images: observe the plant's state plus the scenario's camera noise (still through the estimator)");
  sim->add_option("--video", sim_args.video, "Write the raw camera frames losslessly (FFV1, .avi or .mkv)");
  sim->add_option("--overlay", sim_args.overlay,
                  "Write an annotated video: tracked pose, reference, planned path (FFV1, .avi or .mkv)");
  addBudgetOption(sim, sim_args.budget);
  addProfileOption(sim, sim_args.profile,
                   "The simulated rig's plant profile (docs/plant.md), replacing the scenario's plant.profile");
  sim->add_option("--snapshot", sim_args.snapshots,
                  "SECONDS:FILE.png: write the camera frame taken at that time as a PNG (repeatable)");

  ferro::app::TrackOptions track_options;
  CLI::App* track = app.add_subcommand("track", "Run the tracker over a recorded video; writes TRACKS.csv");
  track->add_option("video", track_options.video, "Video file, device number or capture pipeline")->required();
  track->add_option("--out", track_options.out, "Output CSV (frame, t_s, droplet_x_mm, ..., lost)")->required();
  track->add_option("--rig", track_options.rig, "Rig file or built-in rig name (camera model, blob sizes)");

  ferro::app::CalibrateOptions cal;
  CLI::App* calibrate = app.add_subcommand("calibrate", "Fit a calibrated field map to field measurements; writes FIELD.yaml");
  calibrate->add_option("measurements", cal.measurements, "Measurement CSV: x_mm,y_mm,coil,current_a,bx_mt,by_mt")->required();
  calibrate->add_option("--out", cal.out, "Output field map (FIELD.yaml)")->required();
  calibrate->add_option("--validate", cal.validate, "Held-out measurements (may add the four gradient columns)");
  calibrate->add_option("--report", cal.report, "Write the residuals as JSON (REPORT.json)");
  addScaledOption(calibrate, "--knot-spacing-mm", cal.fit.knot_spacing_m, 1e-3, "Distance between spline knots")
      ->check(kPositive);
  calibrate->add_option("--smoothness", cal.fit.smoothness, "Weight of the third-derivative penalty")
      ->check(kPositive)->capture_default_str();
  calibrate->add_option("--curl-weight", cal.fit.curl_weight, "Weight of the curl-free penalty")
      ->check(kNonNegative)->capture_default_str();
  addScaledOption(calibrate, "--repeat-tolerance-mt", cal.csv.repeat_tolerance_t, 1e-3,
                  "How far repeated readings of one point may differ")->check(kNonNegative);

  ferro::app::MeasureFieldOptions mf;
  CLI::App* measure = app.add_subcommand("measure-field", "Simulated probe measurements of the plant's true field; writes a measurement CSV");
  measure->add_option("--out", mf.out, "Output measurement CSV")->required();
  CLI::Option* from_scenario = measure->add_option("--scenario", mf.scenario, "Measure this scenario's plant (rig, plant seed)");
  measure->add_option("--rig", mf.rig, "Rig file or built-in rig name (default plant)")->excludes(from_scenario)->capture_default_str();
  addScaledOption(measure, "--grid-mm", mf.grid_m, 1e-3, "Side of the square grid, centred")->check(kPositive);
  addScaledOption(measure, "--step-mm", mf.step_m, 1e-3, "Grid step")->check(kPositive);
  addScaledOption(measure, "--reach-mm", mf.reach_m, 1e-3, "Only points this close to the centre")->check(kPositive);
  measure->add_option("--random-points", mf.random_points, "This many random points within reach instead of the grid")
      ->check(kPositive);
  measure->add_option("--current-a", mf.current_a, "Current of every reading (default: the rig's limit)");
  addScaledOption(measure, "--noise-mt", mf.noise_t, 1e-3, "Probe noise per component (standard deviation)")
      ->check(kNonNegative);
  addScaledOption(measure, "--position-error-mm", mf.position_error_m, 1e-3, "Probe position error per axis (standard deviation)")
      ->check(kNonNegative);
  addSeedOption(measure, "--seed", mf.seed, "Seed of the probe's noise, position error and random points")
      ->default_str(std::to_string(mf.seed));
  measure->add_flag("--with-gradients", mf.with_gradients, "Add the true gradient columns (for validation files)");

  RigArgs rig_args;
  rig_args.reply_timeout_ms = rig_args.options.driver.reply_timeout_s * 1e3;
  rig_args.watchdog_ms = rig_args.options.loop.watchdog_s * 1e3;
  rig_args.max_frame_age_ms = rig_args.options.loop.max_frame_age_s * 1e3;
  CLI::App* rig = app.add_subcommand(
      "rig", "Closed loop on the real rig (camera + serial DSP); writes DIR/log.csv and DIR/summary.json");
  rig->add_option("scenario", rig_args.scenario, "Scenario file (YAML): the reference, the rig, the duration")->required();
  rig->add_option("--camera", rig_args.options.camera, "Camera: device number, video file or capture pipeline")
      ->required();
  rig->add_option("--port", rig_args.options.port, "Serial port of the coil driver's DSP (or ferro dsp-emulator's)")
      ->required();
  rig->add_option("--controller", rig_args.options.controller, "Controller")
      ->check(CLI::IsMember(ferro::app::controllerNames()))->capture_default_str();
  rig->add_option("--out", rig_args.options.out_dir, "Output directory (default runs/<scenario>-rig-<controller>)");
  rig->add_option("--settings", rig_args.settings, "Controller settings file (YAML; see config/controllers.yaml)");
  rig->add_option("--baud", rig_args.options.driver.baud, "Serial baud rate")->capture_default_str();
  rig->add_option("--reply-timeout-ms", rig_args.reply_timeout_ms, "Longest wait for the DSP's reply to a command")
      ->check(kPositive)->capture_default_str();
  rig->add_option("--watchdog-ms", rig_args.watchdog_ms,
                  "Stop when this long passes between two commands (the DSP's watchdog)")
      ->check(kPositive)->capture_default_str();
  rig->add_option("--max-frame-age-ms", rig_args.max_frame_age_ms,
                  "A frame older than this when tracked counts as one without the droplet")
      ->check(kPositive)->capture_default_str();

  ferro::app::DspEmulatorOptions dsp;
  double dsp_watchdog_ms = dsp.settings.watchdog_s * 1e3;
  double dsp_delay_ms = 0.0;
  int dsp_dead_coil = 0;
  double dsp_delay_fraction = 1.0;
  std::string dsp_rig = "paper";
  CLI::App* emulator = app.add_subcommand(
      "dsp-emulator", "Coil-driver DSP emulator on a pseudo-terminal; prints its path first, serves until stopped");
  emulator->add_option("--rig", dsp_rig, "Rig file or built-in rig name (the current limit)")->capture_default_str();
  emulator->add_option("--watchdog-ms", dsp_watchdog_ms, "Zero the coils when no valid command comes for this long")
      ->check(kPositive)->capture_default_str();
  emulator->add_option("--faults-after", dsp.settings.faults.after_commands,
                       "Answer this many commands faithfully before injecting drops, corruption and delays")
      ->check(kNonNegative)->capture_default_str();
  emulator->add_option("--drop", dsp.settings.faults.drop_probability, "Probability of not sending a reply")
      ->check(finiteRange(0.0, 1.0))->capture_default_str();
  emulator->add_option("--corrupt", dsp.settings.faults.corrupt_probability,
                       "Probability of changing one byte of a reply")->check(finiteRange(0.0, 1.0))->capture_default_str();
  emulator->add_option("--delay-ms", dsp_delay_ms, "Hold replies back by this long")
      ->check(finiteRange(0.0, 10000.0))->capture_default_str();
  emulator->add_option("--delay-fraction", dsp_delay_fraction, "Fraction of the replies held back by --delay-ms")
      ->check(finiteRange(0.0, 1.0))->capture_default_str();
  emulator->add_option("--stop-after", dsp.settings.faults.stop_after_commands,
                       "Hang after answering this many commands: no more answers, the watchdog zeroes the coils")
      ->check(kNonNegative);
  emulator->add_option("--overcurrent-after", dsp.settings.faults.overcurrent_after_commands,
                       "Trip an over-current after this many commands")->check(kNonNegative);
  emulator->add_option("--dead-coil", dsp_dead_coil,
                       "This coil (1-5) has an open winding: it carries and measures no current, with no fault bit")
      ->check(CLI::Range(1, ferro::kNumCoils));
  addSeedOption(emulator, "--seed", dsp.settings.faults.seed, "Seed of the injected faults")
      ->default_str(std::to_string(dsp.settings.faults.seed));
  emulator->add_option("--log", dsp.command_log, "Write every command applied to this CSV file");

  BenchArgs bench_args;
  CLI::App* bench = app.add_subcommand(
      "bench", "Closed-loop timing over the paper scenarios (both controllers, camera in the loop): solve and cycle "
               "percentiles, iterations, deadline misses, fallbacks");
  bench->add_flag("--check", bench_args.check,
                  "Exit 1 when a cycle missed its deadline, a run stopped early or the NMPC's p99 solve exceeds half the cycle");
  bench->add_option("--json", bench_args.json, "Write the results as JSON");
  bench->add_option("--scenarios", bench_args.scenarios, "Scenario files (default scenarios/paper-*.yaml)");
  bench->add_option("--controllers", bench_args.options.controllers, "Controllers")
      ->check(CLI::IsMember(ferro::app::controllerNames()))->delimiter(',')->capture_default_str();
  bench->add_option("--max-duration-s", bench_args.options.max_duration_s,
                    "Cut every run to at most this long (0: the scenarios' durations); the JSON records it")
      ->check(kNonNegative)->capture_default_str();
  bench->add_option("--out", bench_args.options.out_dir, "Directory of the runs' logs")->capture_default_str();
  bench->add_option("--settings", bench_args.settings, "Controller settings file (YAML; see config/controllers.yaml)");
  bench->add_flag("--no-camera", bench_args.no_camera, "Skip the images (time the controllers without the tracker)");

  StudyArgs study_args;
  study_args.options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  study_args.options.plot_script = FERRO_PLOT_SCRIPT;
  CLI::App* study = app.add_subcommand(
      "study", "NMPC vs PID over scenarios and seeds, in parallel: DIR/report.md, DIR/results.csv, DIR/plots/*.png");
  study->add_option("scenarios", study_args.scenarios,
                    "Scenario files (default scenarios/{paper,fast,hard,transport}-*.yaml)");
  study->add_option("--controllers", study_args.controllers, "Comma-separated controllers")->capture_default_str();
  study->add_option("--seeds", study_args.options.seeds, "Seeds per scenario and controller (plant.seed and the next ones)")
      ->capture_default_str();
  study->add_option("--out", study_args.options.out_dir, "Output directory")->capture_default_str();
  study->add_option("--jobs", study_args.options.jobs, "Runs at a time (default: the number of cores)")
      ->capture_default_str();
  study->add_option("--settings", study_args.options.settings_file, "Controller settings file passed to every run");
  study->add_flag("--no-camera", study_args.no_camera, "Every run without the images (ferro sim --no-camera)");
  study->add_option("--plot-script", study_args.options.plot_script, "The matplotlib script that draws DIR/plots")
      ->capture_default_str();
  study->add_option("--python", study_args.options.python, "The Python (with matplotlib) that runs the plot script")
      ->capture_default_str();
  study->add_flag("--no-plots", study_args.no_plots, "Skip the plots");
  addBudgetOption(study, study_args.options.budget);
  study_args.options.profile = ferro::app::PlantProfile::kPaper;
  addProfileOption(study, study_args.options.profile,
                   "The plant profile of every run (docs/plant.md), replacing the scenarios' plant.profile "
                   "(default: paper)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (sim->parsed()) return runSim(sim_args, commandLine(argc, argv));
    if (bench->parsed()) return runBenchCommand(bench_args);
    if (study->parsed()) return runStudyCommand(study_args, argc, argv);
    if (track->parsed()) return runTrack(track_options);
    if (calibrate->parsed()) return (ferro::app::calibrate(cal, std::cout), 0);
    if (measure->parsed()) return (ferro::app::measureField(mf, std::cout), 0);
    if (rig->parsed()) return runRig(rig_args, commandLine(argc, argv));
    if (emulator->parsed()) {
      dsp.settings.max_current_a = ferro::loadRig(dsp_rig).coils.max_current_a;
      dsp.settings.watchdog_s = dsp_watchdog_ms * 1e-3;
      dsp.settings.faults.delay_s = dsp_delay_ms * 1e-3;
      dsp.settings.faults.dead_coil = dsp_dead_coil - 1;
      dsp.settings.faults.delay_probability = dsp_delay_fraction;
      return ferro::app::serveDspEmulator(dsp, stdout);
    }
  } catch (const ferro::ConfigError& e) {
    std::cerr << "ferro: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "ferro: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ferro: " << e.what() << "\n";
    return kExitRuntimeFault;
  }
  return kExitBadInput;
}
