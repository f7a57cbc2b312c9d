#pragma once
// A sweep file (`ferro study --sweep SWEEP.yaml`, docs/benchmarks.md "Sweeps"): the product of
// scenarios × controllers × settings files × seeds × the values of varied scenario keys.
//
//   scenarios: [scenarios/paper-circle-w02-tangential.yaml, scenarios/paper-transport-line.yaml]
//   controllers: [nmpc, pid]
//   seeds: 3
//   settings: [config/a.yaml, config/b.yaml]      # optional: each run once with each
//   vary:
//     plant.calibration_error: [0.0, 0.05, 0.1, 0.2]
//     plant.true_rig.droplet.drag_n_s_per_m: [0.6e-3, 1.0e-3, 1.6e-3]
//
// A varied key is a dotted path into a scenario file; each combination of values is written into
// a copy of each scenario, which is then read as strictly as any scenario file.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace ferro::app {

struct SweepKey {
  /// A dotted path into a scenario file, "plant.calibration_error".
  std::string key;
  /// The values in the order given (scalars or lists, as YAML).
  std::vector<YAML::Node> values;
};

struct SweepSpec {
  std::string file;
  std::vector<std::string> scenario_files;
  std::vector<std::string> controllers;
  int seeds = 1;
  std::vector<std::string> settings_files;
  std::vector<SweepKey> vary;
};

/// Reads and checks a sweep file (paths in it relative to the working folder, as on the command
/// line). Throws ConfigError naming the file and key.
SweepSpec loadSweep(const std::string& file);

/// How many combinations of values the keys make (1 with none).
long combinationCount(const std::vector<SweepKey>& vary);
/// The value index of each key in combination `index` (the last key varying fastest).
std::vector<std::size_t> combination(const std::vector<SweepKey>& vary, long index);

/// A value as the report and results.csv show it: a scalar as written, a list in flow style.
std::string valueText(const YAML::Node& value);

/// The scenario text `yaml_text` with `key` set to `value` (maps on the way made as needed).
/// Throws std::invalid_argument naming the key when the path runs through something that is not
/// a mapping.
std::string withValue(const std::string& yaml_text, const std::string& key, const YAML::Node& value);

}  // namespace ferro::app
