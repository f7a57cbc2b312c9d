#include "ferro/app/sweep_report.hpp"

#include <cmath>
#include <map>
#include <vector>

#include <fmt/format.h>

namespace ferro::app {
namespace {

using nlohmann::json;

/// A controller breaks at the first value at which fewer than this share of its runs succeed.
constexpr double kBreakSuccessRate = 0.5;

/// What a run is judged by: its task's main error (or, for manipulation, the objects done).
struct Judged {
  const char* title;
  const char* pointer;
  int digits;
};

Judged judgedBy(const Scenario& scenario) {
  switch (scenario.task) {
    case TaskKind::kTrack:
      return {"droplet rms [mm]", "/droplet_error_mm/rms", 3};
    case TaskKind::kTransport:
      return {"ball rms [mm]", "/ball_error_mm/rms", 3};
    case TaskKind::kManipulate:
      return {"objects done", "/objects_done", 1};
  }
  return {"", "", 0};
}

/// Ran to its end and, where the task has an end, reached it.
bool succeeded(const StudyRun& run, const Scenario& scenario) {
  if (run.outcome != RunOutcome::kCompleted) return false;
  if (scenario.task == TaskKind::kTrack) return true;
  const json completed = run.summary.value("completed", json(nullptr));
  return completed.is_boolean() && completed.get<bool>();
}

struct Cell {
  int runs = 0;
  int succeeded = 0;
  double metric_sum = 0.0;
  int metric_count = 0;
  double axis_sum = 0.0;
  int axis_count = 0;

  double rate() const { return runs == 0 ? 0.0 : static_cast<double>(succeeded) / runs; }
  std::string metric(int digits) const {
    return metric_count == 0 ? "n/a" : fmt::format("{:.{}f}", metric_sum / metric_count, digits);
  }
};

/// Success of each controller at each pair of two keys' values (the rest pooled): a failure that
/// only a combination brings — pooled away in the one-key tables — shows here.
std::string pairTables(const StudyResult& result, const StudyOptions& options, std::size_t source,
                       const Scenario& scenario) {
  std::string md;
  for (std::size_t a = 0; a < options.vary.size(); ++a) {
    for (std::size_t b = a + 1; b < options.vary.size(); ++b) {
      const SweepKey& row_key = options.vary[a];
      const SweepKey& column_key = options.vary[b];
      // cells[controller][row value][column value]
      std::map<std::string, std::map<std::string, std::map<std::string, Cell>>> cells;
      bool any_failure = false;
      for (const StudyRun& run : result.runs) {
        const StudyCase& c = result.cases[run.scenario];
        if (c.source != source) continue;
        Cell& cell = cells[run.controller][c.values[a]][c.values[b]];
        ++cell.runs;
        const bool ok = succeeded(run, result.scenarios[run.scenario]);
        cell.succeeded += ok ? 1 : 0;
        any_failure = any_failure || !ok;
      }
      if (!any_failure) continue;  // all succeeded: the one-key tables say it all
      md += fmt::format("\n#### {}: success by `{}` (rows) and `{}` (columns)\n",
                        scenario.name.substr(0, scenario.name.find(" [")), row_key.key, column_key.key);
      for (const std::string& controller : options.controllers) {
        md += fmt::format("\n| {} |", controller);
        std::string rule = "|---|";
        for (const YAML::Node& v : column_key.values) {
          md += fmt::format(" {} |", valueText(v));
          rule += "---|";
        }
        md += "\n" + rule + "\n";
        std::vector<std::string> broken;
        for (const YAML::Node& r : row_key.values) {
          const std::string row = valueText(r);
          md += fmt::format("| {} |", row);
          for (const YAML::Node& v : column_key.values) {
            const Cell& cell = cells[controller][row][valueText(v)];
            const bool breaks = cell.runs > 0 && cell.rate() < kBreakSuccessRate;
            md += fmt::format(breaks ? " **{}/{}** |" : " {}/{} |", cell.succeeded, cell.runs);
            if (breaks) {
              broken.push_back(fmt::format("{} = {} with {} = {}", row_key.key, row, column_key.key, valueText(v)));
            }
          }
          md += "\n";
        }
        if (!broken.empty()) {
          std::string where;
          for (const std::string& w : broken) where += (where.empty() ? "" : "; ") + w;
          md += fmt::format("\n{} breaks (fewer than half succeed) at {}.\n", controller, where);
        }
      }
    }
  }
  return md;
}

}  // namespace

std::string sweepReport(const StudyResult& result, const StudyOptions& options) {
  if (options.vary.empty()) return "";
  std::string md =
      "\n## Degradation with each varied key\n\n"
      "For each scenario and each key the sweep varied (`" +
      options.sweep_file +
      "`): every run with that value of the key, all values of the other keys and all seeds pooled. Success = ran "
      "to its end without an interlock stopping it and, for a transport or manipulation, completed its task. A "
      "controller **breaks** at the first value at which fewer than half its runs succeed. Per run: `results.csv` "
      "(one column per varied key).\n";
  for (std::size_t source = 0; source < options.scenario_files.size(); ++source) {
    std::size_t first_case = result.cases.size();
    for (std::size_t c = 0; c < result.cases.size(); ++c) {
      if (result.cases[c].source == source) {
        first_case = c;
        break;
      }
    }
    if (first_case == result.cases.size()) continue;
    const Scenario& scenario = result.scenarios[first_case];
    const Judged judged = judgedBy(scenario);
    const bool track = scenario.task == TaskKind::kTrack;
    for (std::size_t k = 0; k < options.vary.size(); ++k) {
      const SweepKey& key = options.vary[k];
      // cells[value text][controller]
      std::map<std::string, std::map<std::string, Cell>> cells;
      for (const StudyRun& run : result.runs) {
        const StudyCase& c = result.cases[run.scenario];
        if (c.source != source) continue;
        Cell& cell = cells[c.values[k]][run.controller];
        ++cell.runs;
        cell.succeeded += succeeded(run, result.scenarios[run.scenario]) ? 1 : 0;
        if (!run.summary.is_object()) continue;
        const json::json_pointer metric(judged.pointer);
        if (run.summary.contains(metric) && run.summary[metric].is_number()) {
          cell.metric_sum += run.summary[metric].get<double>();
          ++cell.metric_count;
        }
        const json::json_pointer axis("/angle_error_deg/rms");
        if (track && run.summary.contains(axis) && run.summary[axis].is_number()) {
          cell.axis_sum += run.summary[axis].get<double>();
          ++cell.axis_count;
        }
      }
      md += fmt::format("\n### {} against `{}`\n\n| {} |", scenario.name.substr(0, scenario.name.find(" [")), key.key,
                        key.key);
      std::string rule = "|---|";
      for (const std::string& controller : options.controllers) {
        md += fmt::format(" {0} success | {0} {1} |", controller, judged.title);
        rule += "---|---|";
        if (track) {
          md += fmt::format(" {} axis rms [°] |", controller);
          rule += "---|";
        }
      }
      md += "\n" + rule + "\n";
      // The first value at which a controller's runs fail at all, and at which most do.
      std::map<std::string, std::string> first_failure, breaks;
      for (const YAML::Node& value : key.values) {
        const std::string text = valueText(value);
        md += fmt::format("| {} |", text);
        for (const std::string& controller : options.controllers) {
          const Cell& cell = cells[text][controller];
          md += fmt::format(" {}/{} | {} |", cell.succeeded, cell.runs, cell.metric(judged.digits));
          if (track) {
            md += cell.axis_count == 0 ? std::string(" n/a |")
                                       : fmt::format(" {:.2f} |", cell.axis_sum / cell.axis_count);
          }
          if (cell.succeeded < cell.runs && first_failure.count(controller) == 0) {
            first_failure[controller] = fmt::format("{} ({} of {} runs)", text, cell.runs - cell.succeeded, cell.runs);
          }
          if (cell.runs > 0 && cell.rate() < kBreakSuccessRate && breaks.count(controller) == 0) {
            breaks[controller] = text;
          }
        }
        md += "\n";
      }
      md += "\n";
      for (const std::string& controller : options.controllers) {
        if (first_failure.count(controller) == 0) {
          md += fmt::format("- {} succeeds at every value.\n", controller);
          continue;
        }
        md += fmt::format("- {} first fails at {} = {}; {}.\n", controller, key.key, first_failure[controller],
                          breaks.count(controller) != 0
                              ? "breaks at " + breaks[controller]
                              : std::string("never breaks (at least half succeed at every value)"));
      }
    }
    md += pairTables(result, options, source, scenario);
  }
  return md;
}

}  // namespace ferro::app
