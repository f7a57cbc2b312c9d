#include "ferro/app/bench_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "ferro/app/budget_fit.hpp"
#include "ferro/app/run_metrics.hpp"
#include "ferro/app/run_recorder.hpp"
#include "ferro/app/provenance.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"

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

/// The per-cycle columns the bench needs from a log.csv.
struct LogSamples {
  std::vector<double> solve_ms, cycle_ms, iterations;
  /// The cycle's time outside the solve (track, estimate, send) [ms].
  std::vector<double> rest_ms;
  /// Every solve's wall time and work, per log.
  std::vector<std::vector<SolveSample>> solves;
  long cycles = 0;
};

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

/// Reads the log: every row counts as a cycle; rows whose controller solved (status other than
/// safe_stop) count as solves.
void readLog(const std::string& path, LogSamples& samples) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the run's log");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": the run's log is empty");
  const std::vector<std::string> header = splitCsvLine(line);
  auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(path + ": the run's log has no column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t solve = column("solve_ms"), cycle = column("cycle_ms"), status = column("status"),
                    iterations = column("iterations"), trials = column("trial_points"),
                    regularized = column("regularized"), virtual_ms = column("virtual_ms");
  const std::size_t needed = std::max({solve, cycle, status, iterations, trials, regularized, virtual_ms}) + 1;
  std::vector<SolveSample>& solves = samples.solves.emplace_back();
  while (std::getline(in, line)) {
    const std::vector<std::string> f = splitCsvLine(line);
    if (f.size() < needed) throw std::runtime_error(path + ": a row of the run's log has too few columns");
    ++samples.cycles;
    samples.cycle_ms.push_back(std::stod(f[cycle]));
    if (f[status] == "safe_stop") continue;
    const SolveSample sample{std::stod(f[solve]), std::stoi(f[iterations]), std::stoi(f[trials]),
                             std::stoi(f[regularized]), std::stod(f[virtual_ms])};
    samples.solve_ms.push_back(sample.wall_ms);
    samples.iterations.push_back(sample.iterations);
    samples.rest_ms.push_back(samples.cycle_ms.back() - sample.wall_ms);
    solves.push_back(sample);
  }
}

std::string runDirName(const std::string& scenario, const std::string& controller) {
  return scenario + "-" + controller;
}

std::string format(const json& value, const char* pattern) {
  if (!value.is_number()) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, pattern, value.get<double>());
  return text;
}

std::string quad(const json& stats, const std::vector<const char*>& keys, const char* pattern) {
  std::string out;
  for (const char* key : keys) out += (out.empty() ? "" : " / ") + format(stats[key], pattern);
  return out;
}

/// The virtual budget against this machine's wall clock, per problem (tracking, transport: a
/// run with a ball outcome is a transport), over the runs whose summary says they ran on the
/// virtual budget; null when none did. `margin_ms`: the cycle less the longest solve the virtual
/// budget permits here (p99) and the rest of the cycle (p99).
json budgetComparison(const LogSamples& samples, const std::vector<json>& summaries) {
  std::vector<SolveSample> tracking, transport;
  double tracking_ms = 0.0, transport_ms = 0.0;
  for (std::size_t i = 0; i < summaries.size() && i < samples.solves.size(); ++i) {
    const json& s = summaries[i];
    if (!s.contains("budget") || s["budget"].value("mode", "") != mpc::toString(mpc::BudgetMode::kVirtual)) continue;
    const bool is_transport = s.value("completed", json(nullptr)).is_boolean();
    std::vector<SolveSample>& into = is_transport ? transport : tracking;
    // A controller that does not solve (the PID) has no work to compare.
    std::copy_if(samples.solves[i].begin(), samples.solves[i].end(), std::back_inserter(into),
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
    if (longest.is_object() && longest["p99"].is_number()) longest_ms = std::max(longest_ms, longest["p99"].get<double>());
  }
  const double rest_p99 = percentile(samples.rest_ms, 0.99);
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
    out += std::string("virtual budget, ") + name + ": " + format(b["budget_ms"], "%.1f") + " ms permits " +
           format(b["longest_permitted_solve_ms"]["p99"], "%.2f") + " ms here (p99; max " +
           format(b["longest_permitted_solve_ms"]["max"], "%.2f") + "); wall / virtual p50/p99/max " +
           quad(b["slowdown"], {"p50", "p99", "max"}, "%.2f") + "; per iteration " +
           quad(b["iteration_ms"], {"p50", "p99", "max"}, "%.3f") + " ms over " + std::to_string(b["solves"].get<int>()) +
           " solves\n";
  }
  out += "virtual budget: margin to the cycle " + format(budget["margin_ms"], "%.2f") +
         " ms (cycle less the longest permitted solve and the rest of the cycle, p99 " +
         format(budget["rest_of_cycle_ms_p99"], "%.2f") + " ms)\n";
  return out;
}

}  // namespace

std::vector<std::string> paperScenarioFiles(const std::string& dir) {
  return scenarioFiles(dir, {"paper-"}, "run from the repository root or pass --scenarios");
}

json controllerTiming(const std::vector<std::string>& log_files, const std::vector<json>& summaries) {
  LogSamples samples;
  for (const std::string& file : log_files) readLog(file, samples);
  int deadline_misses = 0, fallbacks = 0;
  for (const json& s : summaries) {
    deadline_misses += s["deadline_misses"].get<int>();
    fallbacks += s["fallbacks"].get<int>();
  }
  json out;
  out["runs"] = log_files.size();
  out["cycles"] = samples.cycles;
  out["solves"] = samples.solve_ms.size();
  out["solve_ms"] = percentiles(samples.solve_ms, {{"p50", 0.5}, {"p90", 0.9}, {"p99", 0.99}});
  out["cycle_ms"] = percentiles(samples.cycle_ms, {{"p50", 0.5}, {"p90", 0.9}, {"p99", 0.99}});
  out["iterations"] = percentiles(samples.iterations, {{"p50", 0.5}, {"p99", 0.99}});
  out["deadline_misses"] = deadline_misses;
  out["fallbacks"] = fallbacks;
  const json budget = budgetComparison(samples, summaries);
  if (!budget.is_null()) out["budget"] = budget;
  return out;
}

json runBench(const BenchOptions& options, const BenchLimits& limits) {
  if (options.scenario_files.empty()) throw std::invalid_argument("bench: no scenarios to run");
  if (options.controllers.empty()) throw std::invalid_argument("bench: no controllers to run");
  if (!(options.max_duration_s >= 0.0)) throw std::invalid_argument("bench: the duration cap must be >= 0");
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
    std::vector<std::string> logs;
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
        *options.progress << "bench [" << done << "/" << total << "] " << scenario.name << " with " << controller
                          << " (" << scenario.duration_s << " s)" << std::endl;
      }
      json summary;
      try {
        summary = runSimulation(scenario, sim);
      } catch (const std::invalid_argument& e) {
        // The controller cannot do this task (e.g. no ball-transport mode): nothing ran.
        bench["skipped"].push_back({{"scenario", scenario.name}, {"controller", controller}, {"reason", e.what()}});
        if (options.progress != nullptr) *options.progress << "  skipped: " << e.what() << std::endl;
        continue;
      }
      logs.push_back((std::filesystem::path(sim.out_dir) / "log.csv").string());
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
                               {"dir", sim.out_dir}});
    }
    bench[controller] = controllerTiming(logs, summaries);
  }
  bench["load_avg_1m"]["end"] = orNull(loadAverage1m());
  if (bench.contains("nmpc") && bench["nmpc"].contains("budget")) {
    json& budget = bench["nmpc"]["budget"];
    budget["margin_ms"] = orNull(period_s * 1e3 - budget["longest_permitted_solve_ms"].get<double>() -
                                 budget.value("rest_of_cycle_ms_p99", std::nan("")));
  }

  const std::vector<std::string> failures = checkBench(bench, limits);
  bench["check"] = {{"passed", failures.empty()},
                    {"failures", failures},
                    {"max_deadline_misses", limits.max_deadline_misses},
                    {"solve_p99_limit_ms", limits.max_solve_p99_fraction * period_s * 1e3}};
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
      failures.push_back(controller + ": " + std::to_string(misses) + " cycles missed their deadline (allowed " +
                         std::to_string(limits.max_deadline_misses) + ")");
    }
    if (controller != "nmpc") continue;
    if (c.contains("budget")) {
      // The claim is that a solve the virtual budget permits, with the rest of the cycle, fits the cycle here.
      const json& budget = c["budget"];
      const double longest = budget["longest_permitted_solve_ms"].get<double>();
      const json& rest = budget.value("rest_of_cycle_ms_p99", json());
      const double rest_ms = rest.is_number() ? rest.get<double>() : 0.0;
      const double period_ms = bench.at("period_ms").get<double>();
      if (longest + rest_ms > period_ms) {
        failures.push_back("nmpc: the virtual budget permits solves of " + format(json(longest), "%.2f ms") +
                           " here (at this machine's p99 slowdown); with the rest of the cycle (" +
                           format(json(rest_ms), "%.2f ms") + ") beyond the " + format(json(period_ms), "%.0f ms") +
                           " cycle");
      }
    }
    const json& p99 = c.at("solve_ms").at("p99");
    if (!p99.is_number()) {
      failures.push_back("nmpc: no solves were measured");
    } else if (p99.get<double>() > limit_ms) {
      failures.push_back("nmpc: p99 solve " + format(p99, "%.2f ms") + " exceeds " + format(json(limit_ms), "%.2f ms") +
                         " (" + format(json(limits.max_solve_p99_fraction * 100.0), "%.0f") + " % of the " +
                         format(bench.at("period_ms"), "%.0f ms") + " cycle)");
    }
  }
  for (const json& run : bench.at("runs")) {
    // A task cut short by --max-duration-s is not expected to be done by its end.
    const bool cut_short = run.value("cut", false) && run.at("stop") == kIncompleteStop;
    if (run.at("stop") != "completed" && !cut_short) {
      failures.push_back(run.at("scenario").get<std::string>() + " with " + run.at("controller").get<std::string>() +
                         " stopped before its end (" + run.at("stop").get<std::string>() + ")");
    }
  }
  return failures;
}

std::string benchTable(const json& bench) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-6s %7s  %-31s  %-31s  %-17s %6s %9s\n", "", "solves",
                "solve ms p50 / p90 / p99 / max", "cycle ms p50 / p90 / p99 / max", "iter p50/p99/max", "missed",
                "fallbacks");
  out << line;
  for (const std::string& controller : bench.at("controllers").get<std::vector<std::string>>()) {
    if (!bench.contains(controller)) continue;
    const json& c = bench.at(controller);
    std::snprintf(line, sizeof line, "%-6s %7lld  %-31s  %-31s  %-17s %6d %9d\n", controller.c_str(),
                  c.at("solves").get<long long>(), quad(c["solve_ms"], {"p50", "p90", "p99", "max"}, "%.2f").c_str(),
                  quad(c["cycle_ms"], {"p50", "p90", "p99", "max"}, "%.2f").c_str(),
                  quad(c["iterations"], {"p50", "p99", "max"}, "%.0f").c_str(), c.at("deadline_misses").get<int>(),
                  c.at("fallbacks").get<int>());
    out << line;
  }
  out << bench.at("runs").size() << " runs of " << bench.at("scenarios").size() << " scenarios, camera "
      << (bench.at("camera").get<bool>() ? "in the loop" : "off");
  if (bench.at("max_duration_s").is_number()) out << ", each cut to " << bench["max_duration_s"].get<double>() << " s";
  out << "; load average " << format(bench["load_avg_1m"]["start"], "%.2f") << " -> "
      << format(bench["load_avg_1m"]["end"], "%.2f") << " on " << bench.at("cores") << " cores\n";
  for (const json& s : bench.at("skipped")) {
    out << "skipped " << s.at("scenario").get<std::string>() << " with " << s.at("controller").get<std::string>()
        << ": " << s.at("reason").get<std::string>() << "\n";
  }
  if (bench.contains("nmpc") && bench["nmpc"].contains("budget")) out << virtualBudgetLines(bench["nmpc"]["budget"]);
  const json& check = bench.at("check");
  // The check pools every NMPC cycle; a scenario over the limit on its own is worth a look.
  for (const json& run : bench.at("runs")) {
    if (run.at("controller") != "nmpc" || !run.contains("solve_ms")) continue;
    const json& p99 = run.at("solve_ms").at("p99");
    if (p99.is_number() && p99.get<double>() > check["solve_p99_limit_ms"].get<double>()) {
      out << "note: " << run.at("scenario").get<std::string>() << " alone has an NMPC p99 solve of "
          << format(p99, "%.2f ms") << "\n";
    }
  }
  if (check.at("passed").get<bool>()) {
    out << "check: passed (no missed cycle; NMPC p99 solve within " << format(check["solve_p99_limit_ms"], "%.1f ms")
        << ")\n";
  } else {
    for (const json& f : check.at("failures")) out << "check: FAILED: " << f.get<std::string>() << "\n";
  }
  return out.str();
}

}  // namespace ferro::app
