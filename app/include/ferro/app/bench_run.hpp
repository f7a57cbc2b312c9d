#pragma once
// `ferro bench` (design §9): the closed-loop timing run. Every scenario with every controller,
// one after the other in this process (timing runs must not share the cores), through the same
// loop as `ferro sim` (camera in the loop by default). Per controller it reports the solve
// time and the whole cycle time (track + estimate + solve + send) as percentiles over every
// cycle of every run, the iteration counts, deadline misses, fallbacks and the number of
// solves; and it checks that no cycle was missed and the NMPC's p99 solve stays within half
// the rig's cycle.
//
// The samples are the runs' RunTimings, the numbers each run's recorder also writes to its
// log.csv (unrounded here), the counts come from its summary, so the bench measures exactly
// what `ferro sim` records.

#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/run_timings.hpp"
#include "ferro/hardware/stop_signal.hpp"

namespace ferro::app {

struct BenchOptions {
  /// Scenario files, run in this order.
  std::vector<std::string> scenario_files;
  std::vector<std::string> controllers{"nmpc", "pid"};
  /// Each run is cut to at most this long [s] (the JSON says so); 0 keeps the scenarios' own
  /// durations.
  double max_duration_s = 0.0;
  bool camera = true;
  ControllerSettings settings;
  /// Each run writes its log and summary to out_dir/<scenario>-<controller>.
  std::string out_dir = "runs/bench";
  /// Ends the bench early (the current run stops, the rest are not run); null for none.
  const hardware::StopSignal* stop = nullptr;
  /// One line per run as it starts and ends; null for silence.
  std::ostream* progress = nullptr;
};

/// What --check allows.
struct BenchLimits {
  int max_deadline_misses = 0;
  /// The NMPC's p99 solve time may take at most this fraction of the cycle.
  double max_solve_p99_fraction = 0.5;
  /// A run's tracker may take at most this long per frame at its p99 [ms]: twice the design's
  /// 1 ms per frame on one core, for a slower machine than the one it was measured on.
  double max_track_p99_ms = 2.0;
};

/// The scenarios `ferro bench` runs by default: DIR/paper-*.yaml, then DIR/many-objects-*.yaml,
/// each group sorted by name. Throws InputError when DIR is missing or holds none.
std::vector<std::string> paperScenarioFiles(const std::string& dir);

/// Runs the bench and returns its JSON: `nmpc` and `pid` (those asked for) with `solve_ms`
/// {p50,p90,p99,max}, `cycle_ms` {p50,p90,p99,max}, `iterations` {p50,p99,max},
/// `deadline_misses`, `fallbacks`, `solves`, `cycles`, `runs`; `runs` (one object per run),
/// `skipped` (runs a controller cannot do: the scenario, controller and why), `period_ms`,
/// `max_duration_s` (null when not cut), `camera`, `cores`, `load_avg_1m` {start,end}, and
/// `check` (see checkBench). Throws ConfigError for a bad scenario file before running
/// anything.
nlohmann::json runBench(const BenchOptions& options, const BenchLimits& limits = BenchLimits{});

/// The statistics of one controller over its runs' timings and summaries (one each, in the same
/// order).
nlohmann::json controllerTiming(const std::vector<RunTimings>& runs, const std::vector<nlohmann::json>& summaries);

/// What --check finds wrong with a bench's JSON, one message each; empty when it passes: a
/// missed cycle, the NMPC's p99 solve over max_solve_p99_fraction of `period_ms`, NMPC asked
/// for but never solving, a run stopped before its end.
std::vector<std::string> checkBench(const nlohmann::json& bench, const BenchLimits& limits = BenchLimits{});

/// The short table `ferro bench` prints: one row per controller, then the skipped runs, the
/// NMPC runs whose own p99 solve is over the limit (the check pools all runs), and the check's
/// verdict.
std::string benchTable(const nlohmann::json& bench);

}  // namespace ferro::app
