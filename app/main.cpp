// ferro: the command-line program (design §8). Bad files and arguments exit 2 with one message
// naming the file, key and what was expected; runtime faults exit 1.

#include <cstdio>
#include <iostream>
#include <optional>

#include <CLI/CLI.hpp>

#include "ferro/app/controllers.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"
#include "ferro/app/track_video.hpp"
#include "ferro/model/config_error.hpp"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitRuntimeFault = 1;

struct SimArgs {
  std::string scenario;
  std::string controller = "pid";
  std::optional<std::uint64_t> seed;
  std::string out;
  std::string settings;
  bool no_camera = false;
  std::string video;
  std::string overlay;
};

int runSim(const SimArgs& args) {
  ferro::app::Scenario scenario = ferro::app::loadScenario(args.scenario);
  if (args.seed) scenario.plant.seed = *args.seed;
  ferro::app::SimulationOptions options;
  options.controller = args.controller;
  if (!args.settings.empty()) options.settings = ferro::app::loadControllerSettings(args.settings);
  options.out_dir = args.out.empty() ? "runs/" + scenario.name + "-" + args.controller : args.out;
  options.camera = !args.no_camera;
  options.video_path = args.video;
  options.overlay_path = args.overlay;
  const nlohmann::json summary = ferro::app::runSimulation(scenario, options);
  const nlohmann::json& angle = summary["angle_error_deg"]["rms"];
  std::printf("%s with %s: droplet error rms %.3f mm, max %.3f mm; angle error rms %s; max |I| %.2f A; "
              "mean power %.1f W\n",
              scenario.name.c_str(), args.controller.c_str(), summary["droplet_error_mm"]["rms"].get<double>(),
              summary["droplet_error_mm"]["max"].get<double>(),
              angle.is_null() ? "n/a" : (std::to_string(angle.get<double>()).substr(0, 5) + " deg").c_str(),
              summary["max_abs_current_a"].get<double>(), summary["mean_power_w"].get<double>());
  std::printf("wrote %s/log.csv and %s/summary.json\n", options.out_dir.c_str(), options.out_dir.c_str());
  return 0;
}

int runTrack(const ferro::app::TrackOptions& options) {
  const std::int64_t frames = ferro::app::trackVideo(options);
  std::printf("tracked %lld frames of %s; wrote %s\n", static_cast<long long>(frames), options.video.c_str(),
              options.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ferro: control of a ferrofluid droplet robot with five planar electromagnets"};
  app.require_subcommand(1);

  SimArgs sim_args;
  CLI::App* sim = app.add_subcommand("sim", "Closed loop on the simulated rig; writes DIR/log.csv and DIR/summary.json");
  sim->add_option("scenario", sim_args.scenario, "Scenario file (YAML)")->required();
  sim->add_option("--controller", sim_args.controller, "Controller")
      ->check(CLI::IsMember(ferro::app::controllerNames()));
  sim->add_option("--seed", sim_args.seed, "Seed of the plant and camera noise (overrides plant.seed)");
  sim->add_option("--out", sim_args.out, "Output directory (default runs/<scenario>-<controller>)");
  sim->add_option("--settings", sim_args.settings, "Controller settings file (YAML; see config/controllers.yaml)");
  sim->add_flag("--no-camera", sim_args.no_camera,
                "Skip the images: observe the plant's state plus the scenario's camera noise (still through the estimator)");
  sim->add_option("--video", sim_args.video, "Write the raw camera frames losslessly (FFV1, .avi or .mkv)");
  sim->add_option("--overlay", sim_args.overlay,
                  "Write an annotated video: tracked pose, reference, planned path (FFV1, .avi or .mkv)");

  ferro::app::TrackOptions track_options;
  CLI::App* track = app.add_subcommand("track", "Run the tracker over a recorded video; writes TRACKS.csv");
  track->add_option("video", track_options.video, "Video file, device number or capture pipeline")->required();
  track->add_option("--out", track_options.out, "Output CSV (frame, t_s, droplet_x_mm, ..., lost)")->required();
  track->add_option("--rig", track_options.rig, "Rig file or built-in rig name (camera model, blob sizes)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (sim->parsed()) return runSim(sim_args);
    if (track->parsed()) return runTrack(track_options);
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
