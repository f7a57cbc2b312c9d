// ferro bench: the closed-loop timing benchmark (design §9, docs/benchmarks.md).

#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/options.hpp"
#include "ferro/app/bench_run.hpp"
#include "ferro/app/controllers.hpp"

namespace ferro::cli {
namespace {

struct BenchArgs {
  std::vector<std::string> scenarios;
  std::string json;
  std::string settings;
  bool check = false;
  bool no_camera = false;
  app::BenchOptions options;
};

int runBench(BenchArgs& args) {
  app::BenchOptions& options = args.options;
  options.scenario_files = args.scenarios.empty() ? app::paperScenarioFiles("scenarios") : args.scenarios;
  if (!args.settings.empty()) options.settings = app::loadControllerSettings(args.settings);
  options.camera = !args.no_camera;
  options.progress = &std::cerr;
  const hardware::StopSignal stop;
  options.stop = &stop;
  const nlohmann::json bench = app::runBench(options);
  fmt::print("{}", app::benchTable(bench));
  if (!args.json.empty()) {
    std::ofstream out(args.json);
    out << bench.dump(2) << "\n";
    if (!out) throw std::runtime_error(args.json + ": cannot write the bench's JSON");
    fmt::print("wrote {}\n", args.json);
  }
  if (stop.requested()) return kExitRuntimeFault;
  return args.check && !bench["check"]["passed"].get<bool>() ? kExitRuntimeFault : kExitOk;
}

}  // namespace

Command addBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Closed-loop timing over the paper scenarios (both controllers, camera in the loop): solve and cycle "
      "percentiles, iterations, deadline misses, fallbacks");
  bench->add_flag("--check", args->check,
                  "Exit 1 when a cycle missed its deadline, a run stopped early or the NMPC's p99 solve exceeds half "
                  "the cycle");
  bench->add_option("--json", args->json, "Write the results as JSON");
  bench->add_option("--scenarios", args->scenarios,
                    "Scenario files (default scenarios/paper-*.yaml, then scenarios/many-objects-*.yaml)");
  bench->add_option("--controllers", args->options.controllers, "Controllers")
      ->check(CLI::IsMember(app::controllerNames()))
      ->delimiter(',')
      ->capture_default_str();
  bench
      ->add_option("--max-duration-s", args->options.max_duration_s,
                   "Cut every run to at most this long (0: the scenarios' durations); the JSON records it")
      ->check(nonNegative())
      ->capture_default_str();
  bench->add_option("--out", args->options.out_dir, "Directory of the runs' logs")->capture_default_str();
  bench->add_option("--settings", args->settings, "Controller settings file (YAML; see config/controllers.yaml)");
  bench->add_flag("--no-camera", args->no_camera, "Skip the images (time the controllers without the tracker)");
  return {bench, [args] { return runBench(*args); }};
}

}  // namespace ferro::cli
