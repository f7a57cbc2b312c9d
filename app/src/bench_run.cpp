#include "ferro/app/provenance.hpp"
#include "ferro/app/bench_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ferro/app/run_metrics.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"

namespace ferro::app {
namespace {

using nlohmann::json;

json orNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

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
                    iterations = column("iterations");
  const std::size_t needed = std::max({solve, cycle, status, iterations}) + 1;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = splitCsvLine(line);
    if (f.size() < needed) throw std::runtime_error(path + ": a row of the run's log has too few columns");
    ++samples.cycles;
    samples.cycle_ms.push_back(std::stod(f[cycle]));
    if (f[status] == "safe_stop") continue;
    samples.solve_ms.push_back(std::stod(f[solve]));
    samples.iterations.push_back(std::stod(f[iterations]));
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
      if (options.max_duration_s > 0.0) scenario.duration_s = std::min(scenario.duration_s, options.max_duration_s);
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
                               {"solve_ms", summary["solve_ms"]},
                               {"cycle_ms", summary["cycle_ms"]},
                               {"deadline_misses", summary["deadline_misses"]},
                               {"fallbacks", summary["fallbacks"]},
                               {"dir", sim.out_dir}});
    }
    bench[controller] = controllerTiming(logs, summaries);
  }
  bench["load_avg_1m"]["end"] = orNull(loadAverage1m());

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
    if (run.at("stop") != "completed") {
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
