#include "ferro/app/bench_run.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
#include <ostream>
#include <thread>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "ferro/app/budget_fit.hpp"
#include "ferro/app/metric_text.hpp"
#include "ferro/app/run_metrics.hpp"
#include "ferro/app/run_recorder.hpp"
#include "ferro/app/provenance.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

using nlohmann::json;

double maxOf(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(v.begin(), v.end());
}

json percentiles(const std::vector<double>& v, const std::vector<std::pair<const char*, double>>& levels) {
  json out = json::object();
  for (const auto& [name, q] : levels) out[name] = orNull(percentile(v, q));
  out["max"] = orNull(maxOf(v));
  return out;
}

/// Every run's timings of one controller, pooled.
struct PooledTimings {
  std::vector<double> solve_ms, cycle_ms, iterations, rest_ms;
  long cycles = 0;
};

PooledTimings pool(const std::vector<RunTimings>& runs) {
  PooledTimings pooled;
  for (const RunTimings& run : runs) {
    pooled.cycles += static_cast<long>(run.cycle_ms.size());
    pooled.cycle_ms.insert(pooled.cycle_ms.end(), run.cycle_ms.begin(), run.cycle_ms.end());
    pooled.rest_ms.insert(pooled.rest_ms.end(), run.rest_ms.begin(), run.rest_ms.end());
    for (const SolveSample& solve : run.solves) {
      pooled.solve_ms.push_back(solve.wall_ms);
      pooled.iterations.push_back(solve.iterations);
    }
  }
  return pooled;
}

std::string runDirName(const std::string& scenario, const std::string& controller) {
  return scenario + "-" + controller;
}

/// "a / b / c" of the statistics named by `keys`, each with `digits` decimals.
std::string quad(const json& stats, const std::vector<const char*>& keys, int digits) {
  std::string out;
  for (const char* key : keys) out += (out.empty() ? "" : " / ") + metricText(stats[key], digits);
  return out;
}

/// The virtual budget against this machine's wall clock, per problem (tracking, transport: a
/// run with a ball outcome is a transport), over the runs whose summary says they ran on the
/// virtual budget; null when none did. `margin_ms`: the cycle less the longest solve the virtual
/// budget permits here (p99) and the rest of the cycle (p99).
json budgetComparison(const std::vector<RunTimings>& runs, const std::vector<double>& rest_ms,
                      const std::vector<json>& summaries) {
  std::vector<SolveSample> tracking, transport;
  double tracking_ms = 0.0, transport_ms = 0.0;
  for (std::size_t i = 0; i < summaries.size() && i < runs.size(); ++i) {
    const json& s = summaries[i];
    if (!s.contains("budget") || s["budget"].value("mode", "") != mpc::toString(mpc::BudgetMode::kVirtual)) continue;
    const bool is_transport = s.value("completed", json(nullptr)).is_boolean();
    std::vector<SolveSample>& into = is_transport ? transport : tracking;
    // A controller that does not solve (the PID) has no work to compare.
    std::copy_if(runs[i].solves.begin(), runs[i].solves.end(), std::back_inserter(into),
                 [](const SolveSample& solve) { return solve.virtual_ms > 0.0; });
    (is_transport ? transport_ms : tracking_ms) =
        s["budget"].at(is_transport ? "transport_time_budget_ms" : "time_budget_ms").get<double>();
  }
  if (tracking.empty() && transport.empty()) return nullptr;
  json out = {{"mode", mpc::toString(mpc::BudgetMode::kVirtual)}};
  double longest_ms = 0.0;
  for (const auto& [name, solves, budget_ms] :
       {std::tuple{"tracking", &tracking, tracking_ms}, std::tuple{"transport", &transport, transport_ms}}) {
    if (solves->empty()) continue;
    out[name] = compareBudget(*solves, budget_ms);
    const json& longest = out[name]["longest_permitted_solve_ms"];
    if (longest.is_object() && longest["p99"].is_number())
      longest_ms = std::max(longest_ms, longest["p99"].get<double>());
  }
  const double rest_p99 = percentile(rest_ms, 0.99);
  out["longest_permitted_solve_ms"] = longest_ms;
  out["rest_of_cycle_ms_p99"] = orNull(rest_p99);
  return out;
}

/// The table's account of the virtual budget against this machine.
std::string virtualBudgetLines(const json& budget) {
  std::string out;
  for (const char* name : {"tracking", "transport"}) {
    if (!budget.contains(name) || !budget[name]["slowdown"].is_object()) continue;
    const json& b = budget[name];
    out += fmt::format(
        "virtual budget, {}: {} ms permits {} ms here (p99; max {}); wall / virtual p50/p99/max {}; per iteration {} ms "
        "over {} solves\n",
        name, metricText(b["budget_ms"], 1), metricText(b["longest_permitted_solve_ms"]["p99"], 2),
        metricText(b["longest_permitted_solve_ms"]["max"], 2), quad(b["slowdown"], {"p50", "p99", "max"}, 2),
        quad(b["iteration_ms"], {"p50", "p99", "max"}, 3), b["solves"].get<int>());
  }
  out += fmt::format(
      "virtual budget: margin to the cycle {} ms (cycle less the longest permitted solve and the rest of the cycle, p99 "
      "{} ms)\n",
      metricText(budget["margin_ms"], 2), metricText(budget["rest_of_cycle_ms_p99"], 2));
  return out;
}

}  // namespace

std::vector<std::string> paperScenarioFiles(const std::string& dir) {
  // The paper's scenarios, and the many-object transport: a solve with nine other objects and
  // two obstacles to keep clear of is the NMPC's heaviest (issue 15).
  return scenarioFiles(dir, {"paper-", "many-objects-"}, "run from the repository root or pass --scenarios");
}

json controllerTiming(const std::vector<RunTimings>& runs, const std::vector<json>& summaries) {
  const PooledTimings samples = pool(runs);
  int deadline_misses = 0, fallbacks = 0;
  for (const json& s : summaries) {
    deadline_misses += s["deadline_misses"].get<int>();
    fallbacks += s["fallbacks"].get<int>();
  }
  json out;
  out["runs"] = runs.size();
  out["cycles"] = samples.cycles;
  out["solves"] = samples.solve_ms.size();
  out["solve_ms"] = percentiles(samples.solve_ms, {{"p50", 0.5}, {"p90", 0.9}, {"p99", 0.99}});
  out["cycle_ms"] = percentiles(samples.cycle_ms, {{"p50", 0.5}, {"p90", 0.9}, {"p99", 0.99}});
  out["iterations"] = percentiles(samples.iterations, {{"p50", 0.5}, {"p99", 0.99}});
  out["deadline_misses"] = deadline_misses;
  out["fallbacks"] = fallbacks;
  const json budget = budgetComparison(runs, samples.rest_ms, summaries);
  if (!budget.is_null()) out["budget"] = budget;
  return out;
}

json runBench(const BenchOptions& options, const BenchLimits& limits) {
  if (options.scenario_files.empty()) throw InputError("bench: no scenarios to run");
  if (options.controllers.empty()) throw InputError("bench: no controllers to run");
  if (!(options.max_duration_s >= 0.0)) throw InputError("bench: the duration cap must be >= 0");
  // Every file is read before anything runs: a typo fails at once, not after minutes.
  std::vector<Scenario> scenarios;
  for (const std::string& file : options.scenario_files) scenarios.push_back(loadScenario(file));

  json bench;
  bench["load_avg_1m"]["start"] = orNull(loadAverage1m());
  bench["cores"] = std::thread::hardware_concurrency();
  bench["camera"] = options.camera;
  bench["max_duration_s"] = options.max_duration_s > 0.0 ? json(options.max_duration_s) : json(nullptr);
  bench["controllers"] = options.controllers;
  bench["scenarios"] = json::array();
  bench["runs"] = json::array();
  bench["skipped"] = json::array();
  double period_s = std::numeric_limits<double>::infinity();
  for (const Scenario& s : scenarios) {
    bench["scenarios"].push_back(s.name);
    period_s = std::min(period_s, s.rig.cycle_s);
  }
  bench["period_ms"] = period_s * 1e3;

  const std::size_t total = scenarios.size() * options.controllers.size();
  std::size_t done = 0;
  for (const std::string& controller : options.controllers) {
    std::vector<RunTimings> timings;
    std::vector<json> summaries;
    for (Scenario scenario : scenarios) {
      if (options.stop != nullptr && options.stop->requested()) break;
      const bool cut = options.max_duration_s > 0.0 && options.max_duration_s < scenario.duration_s;
      if (cut) scenario.duration_s = options.max_duration_s;
      ++done;
      SimulationOptions sim;
      sim.controller = controller;
      sim.settings = options.settings;
      sim.camera = options.camera;
      sim.stop = options.stop;
      sim.out_dir = (std::filesystem::path(options.out_dir) / runDirName(scenario.name, controller)).string();
      if (options.progress != nullptr) {
        fmt::print(*options.progress, "bench [{}/{}] {} with {} ({:g} s)\n", done, total, scenario.name, controller,
                   scenario.duration_s);
        options.progress->flush();
      }
      SimulationResult run;
      try {
        run = runSimulation(scenario, sim);
      } catch (const InputError& e) {
        // The controller cannot do this task (e.g. no ball-transport mode): nothing ran.
        bench["skipped"].push_back({{"scenario", scenario.name}, {"controller", controller}, {"reason", e.what()}});
        if (options.progress != nullptr) fmt::print(*options.progress, "  skipped: {}\n", e.what());
        continue;
      }
      const json& summary = run.summary;
      timings.push_back(std::move(run.timings));
      summaries.push_back(summary);
      bench["runs"].push_back({{"scenario", scenario.name},
                               {"controller", controller},
                               {"duration_s", summary["duration_s"]},
                               {"cycles", summary["cycles"]},
                               {"stop", summary["stop"]},
                               {"cut", cut},
                               {"solve_ms", summary["solve_ms"]},
                               {"cycle_ms", summary["cycle_ms"]},
                               {"deadline_misses", summary["deadline_misses"]},
                               {"fallbacks", summary["fallbacks"]},
                               {"track_ms", options.camera ? summary.at("stage_ms").at("track") : json()},
                               {"dir", sim.out_dir}});
    }
    bench[controller] = controllerTiming(timings, summaries);
  }
  bench["load_avg_1m"]["end"] = orNull(loadAverage1m());
  if (bench.contains("nmpc") && bench["nmpc"].contains("budget")) {
    json& budget = bench["nmpc"]["budget"];
    // The same sum as the check's (a rest of the cycle not measured counts as none); null when
    // too few solves were timed to fit the budget.
    const json& longest = budget["longest_permitted_solve_ms"];
    const json& rest = budget["rest_of_cycle_ms_p99"];
    budget["margin_ms"] =
        longest.is_number()
            ? orNull(period_s * 1e3 - longest.get<double>() - (rest.is_number() ? rest.get<double>() : 0.0))
            : json();
  }

  const std::vector<std::string> failures = checkBench(bench, limits);
  bench["check"] = {{"passed", failures.empty()},
                    {"failures", failures},
                    {"max_deadline_misses", limits.max_deadline_misses},
                    {"solve_p99_limit_ms", limits.max_solve_p99_fraction * period_s * 1e3},
                    {"track_p99_limit_ms", limits.max_track_p99_ms}};
  return bench;
}

std::vector<std::string> checkBench(const json& bench, const BenchLimits& limits) {
  std::vector<std::string> failures;
  const double limit_ms = limits.max_solve_p99_fraction * bench.at("period_ms").get<double>();
  for (const std::string& controller : bench.at("controllers").get<std::vector<std::string>>()) {
    if (!bench.contains(controller)) {
      failures.push_back(controller + ": no timing (the bench was stopped before it ran)");
      continue;
    }
    const json& c = bench.at(controller);
    const int misses = c.at("deadline_misses").get<int>();
    if (misses > limits.max_deadline_misses) {
      failures.push_back(fmt::format("{}: {} cycles missed their deadline (allowed {})", controller, misses,
                                     limits.max_deadline_misses));
    }
    if (controller != "nmpc") continue;
    if (c.contains("budget") && c["budget"].value("longest_permitted_solve_ms", json()).is_number()) {
      // The claim is that a solve the virtual budget permits, with the rest of the cycle, fits the cycle here.
      const json& budget = c["budget"];
      const double longest = budget["longest_permitted_solve_ms"].get<double>();
      const json& rest = budget.value("rest_of_cycle_ms_p99", json());
      const double rest_ms = rest.is_number() ? rest.get<double>() : 0.0;
      const double period_ms = bench.at("period_ms").get<double>();
      if (longest + rest_ms > period_ms) {
        failures.push_back(fmt::format(
            "nmpc: the virtual budget permits solves of {:.2f} ms here (at this machine's p99 slowdown); with the rest "
            "of the cycle ({:.2f} ms) beyond the {:.0f} ms cycle",
            longest, rest_ms, period_ms));
      }
    }
    const json& p99 = c.at("solve_ms").at("p99");
    if (!p99.is_number()) {
      failures.push_back("nmpc: no solves were measured");
    } else if (p99.get<double>() > limit_ms) {
      failures.push_back(fmt::format("nmpc: p99 solve {:.2f} ms exceeds {:.2f} ms ({:.0f} % of the {:.0f} ms cycle)",
                                     p99.get<double>(), limit_ms, limits.max_solve_p99_fraction * 100.0,
                                     bench.at("period_ms").get<double>()));
    }
  }
  for (const json& run : bench.at("runs")) {
    const json& track = run.value("track_ms", json());
    if (track.is_object() && track["p99"].is_number() && track["p99"].get<double>() > limits.max_track_p99_ms) {
      failures.push_back(fmt::format("{} with {}: the tracker's p99 {:.2f} ms a frame exceeds {:.2f} ms",
                                     run.at("scenario").get<std::string>(), run.at("controller").get<std::string>(),
                                     track["p99"].get<double>(), limits.max_track_p99_ms));
    }
    // A task cut short by --max-duration-s is not expected to be done by its end.
    const bool cut_short = run.value("cut", false) && run.at("stop") == kIncompleteStop;
    if (run.at("stop") != "completed" && !cut_short) {
      failures.push_back(fmt::format("{} with {} stopped before its end ({})", run.at("scenario").get<std::string>(),
                                     run.at("controller").get<std::string>(), run.at("stop").get<std::string>()));
    }
  }
  return failures;
}

std::string benchTable(const json& bench) {
  constexpr const char* kRow = "{:<6} {:>7}  {:<31}  {:<31}  {:<17} {:>6} {:>9}\n";
  std::string out = fmt::format(kRow, "", "solves", "solve ms p50 / p90 / p99 / max", "cycle ms p50 / p90 / p99 / max",
                                "iter p50/p99/max", "missed", "fallbacks");
  for (const std::string& controller : bench.at("controllers").get<std::vector<std::string>>()) {
    if (!bench.contains(controller)) continue;
    const json& c = bench.at(controller);
    out += fmt::format(
        kRow, controller, c.at("solves").get<long long>(), quad(c["solve_ms"], {"p50", "p90", "p99", "max"}, 2),
        quad(c["cycle_ms"], {"p50", "p90", "p99", "max"}, 2), quad(c["iterations"], {"p50", "p99", "max"}, 0),
        c.at("deadline_misses").get<int>(), c.at("fallbacks").get<int>());
  }
  out += fmt::format("{} runs of {} scenarios, camera {}", bench.at("runs").size(), bench.at("scenarios").size(),
                     bench.at("camera").get<bool>() ? "in the loop" : "off");
  if (bench.at("max_duration_s").is_number())
    out += fmt::format(", each cut to {:g} s", bench["max_duration_s"].get<double>());
  out += fmt::format("; load average {} -> {} on {} cores\n", metricText(bench["load_avg_1m"]["start"], 2),
                     metricText(bench["load_avg_1m"]["end"], 2), bench.at("cores").get<unsigned>());
  for (const json& s : bench.at("skipped")) {
    out += fmt::format("skipped {} with {}: {}\n", s.at("scenario").get<std::string>(),
                       s.at("controller").get<std::string>(), s.at("reason").get<std::string>());
  }
  if (bench.contains("nmpc") && bench["nmpc"].contains("budget")) out += virtualBudgetLines(bench["nmpc"]["budget"]);
  const json& check = bench.at("check");
  // The check pools every NMPC cycle; a scenario over the limit on its own is worth a look.
  for (const json& run : bench.at("runs")) {
    if (run.at("controller") != "nmpc" || !run.contains("solve_ms")) continue;
    const json& p99 = run.at("solve_ms").at("p99");
    if (p99.is_number() && p99.get<double>() > check["solve_p99_limit_ms"].get<double>()) {
      out += fmt::format("note: {} alone has an NMPC p99 solve of {}\n", run.at("scenario").get<std::string>(),
                         metricText(p99, 2, " ms"));
    }
  }
  if (check.at("passed").get<bool>()) {
    out += fmt::format("check: passed (no missed cycle; NMPC p99 solve within {})\n",
                       metricText(check["solve_p99_limit_ms"], 1, " ms"));
  } else {
    for (const json& f : check.at("failures")) out += "check: FAILED: " + f.get<std::string>() + "\n";
  }
  return out;
}

}  // namespace ferro::app
