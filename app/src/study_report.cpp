#include "ferro/app/study_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "ferro/app/provenance.hpp"
#include "ferro/app/sweep_report.hpp"

namespace ferro::app {
namespace {

/// What the fallbacks column counts, under each table.
constexpr const char* kFallbackLegend =
    "Fallbacks (summed over the runs): cycles whose solve failed or ran out of its budget without an iterate worth "
    "using, so the previous plan's control for that moment was sent instead (docs/nmpc.md, \"When the budget runs "
    "out\").";

using nlohmann::json;

/// The paper's figures (section IV). Fig. 6 and Fig. 8 plot the error per axis; the text
/// gives the bound those errors generally stayed within.
constexpr double kPaperCircleNoDeformationMm = 0.6;
constexpr double kPaperCircleDeformedMm = 0.9;
constexpr double kPaperBallLineMm = 0.6;
constexpr double kPaperBallCircleMm = 1.0;

std::string fixed(double value, int digits) { return fmt::format("{:.{}f}", value, digits); }

/// "mean ± sd", the mean alone for one value, "n/a" for none.
std::string show(const Spread& s, int digits) {
  if (s.count == 0) return "n/a";
  if (s.count == 1) return fixed(s.mean, digits);
  return fixed(s.mean, digits) + " ± " + fixed(s.stddev, digits);
}

bool isTransport(const Scenario& s) { return s.task == TaskKind::kTransport; }
bool isManipulation(const Scenario& s) { return s.task == TaskKind::kManipulate; }

/// The runs of one scenario and controller that left a summary.
struct Group {
  std::size_t scenario = 0;
  std::string controller;
  int total = 0;
  int stopped = 0;
  int failed = 0;
  std::vector<const json*> summaries;

  Spread metric(const char* pointer) const {
    std::vector<double> values;
    const json::json_pointer p(pointer);
    for (const json* s : summaries) {
      if (s->contains(p) && (*s)[p].is_number()) values.push_back((*s)[p].get<double>());
    }
    return spreadOf(values);
  }
  /// A value each run's summary gives through `of` (NaN for none).
  template <typename Of>
  Spread derived(Of of) const {
    std::vector<double> values;
    for (const json* s : summaries) values.push_back(of(*s));
    return spreadOf(values);
  }
  int sum(const char* key) const {
    int total_count = 0;
    for (const json* s : summaries) total_count += s->value(key, 0);
    return total_count;
  }
  int completedCount() const {
    int n = 0;
    for (const json* s : summaries) n += (*s)["completed"].is_boolean() && (*s)["completed"].get<bool>() ? 1 : 0;
    return n;
  }
  std::string runs() const {
    std::string text = fmt::format("{}/{}", summaries.size(), total);
    if (stopped > 0) text += fmt::format(" ({} stopped)", stopped);
    return text;
  }
};

std::vector<Group> groups(const StudyResult& result, const StudyOptions& options) {
  std::vector<Group> out;
  for (std::size_t s = 0; s < result.scenarios.size(); ++s) {
    for (const std::string& controller : options.controllers) {
      Group g;
      g.scenario = s;
      g.controller = controller;
      for (const StudyRun& run : result.runs) {
        if (run.scenario != s || run.controller != controller) continue;
        ++g.total;
        if (run.summary.is_object()) g.summaries.push_back(&run.summary);
        g.stopped += run.outcome == RunOutcome::kStopped ? 1 : 0;
        g.failed += run.outcome == RunOutcome::kFailed || run.outcome == RunOutcome::kNotRun ? 1 : 0;
      }
      out.push_back(std::move(g));
    }
  }
  return out;
}

std::string paperCell(const Scenario& scenario) {
  const std::optional<PaperFigure> figure = paperFigure(scenario);
  return figure ? "≤ " + fixed(figure->error_mm, 1) : "—";
}

void trackTable(std::string& md, const StudyResult& result, const std::vector<Group>& all) {
  md +=
      "| scenario | controller | runs | droplet error rms [mm] | p95 [mm] | max [mm] | per-axis max [mm] | paper [mm] | "
      "angle error rms [deg] | max abs I [A] | mean power [W] | solve p99 [ms] | fallbacks | missed cycles |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Group& g : all) {
    const Scenario& s = result.scenarios[g.scenario];
    if (isTransport(s) || isManipulation(s)) continue;
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", s.name, g.controller,
                      g.runs(), show(g.metric("/droplet_error_mm/rms"), 3), show(g.metric("/droplet_error_mm/p95"), 3),
                      show(g.metric("/droplet_error_mm/max"), 3), show(g.metric("/droplet_error_mm/axis_max"), 3),
                      paperCell(s), show(g.metric("/angle_error_deg/rms"), 1), show(g.metric("/max_abs_current_a"), 2),
                      show(g.metric("/mean_power_w"), 1), show(g.metric("/solve_ms/p99"), 2), g.sum("fallbacks"),
                      g.sum("deadline_misses"));
  }
}

void transportTable(std::string& md, const StudyResult& result, const std::vector<Group>& all) {
  md +=
      "| scenario | controller | runs | ball error rms [mm] | p95 [mm] | max [mm] | paper [mm] | ball progress | "
      "completed | time to complete [s] | max abs I [A] | mean power [W] | solve p99 [ms] | fallbacks |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Group& g : all) {
    const Scenario& s = result.scenarios[g.scenario];
    if (!isTransport(s)) continue;
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {} | {} | {} | {} | {} |\n", s.name,
                      g.controller, g.runs(), show(g.metric("/ball_error_mm/rms"), 3),
                      show(g.metric("/ball_error_mm/p95"), 3), show(g.metric("/ball_error_mm/max"), 3), paperCell(s),
                      show(g.metric("/ball_progress"), 2), g.completedCount(), g.summaries.size(),
                      show(g.metric("/time_to_complete_s"), 1), show(g.metric("/max_abs_current_a"), 2),
                      show(g.metric("/mean_power_w"), 1), show(g.metric("/solve_ms/p99"), 2), g.sum("fallbacks"));
  }
}

/// The largest final error of the objects a run's task is about [mm]; NaN without any.
double worstFinalError(const json& summary) {
  double worst = std::nan("");
  if (!summary.contains("objects") || !summary["objects"].is_array()) return worst;
  for (const json& o : summary["objects"]) {
    if (o.value("concerned", false) && o["final_error_mm"].is_number()) {
      const double e = o["final_error_mm"].get<double>();
      worst = std::isnan(worst) ? e : std::max(worst, e);
    }
  }
  return worst;
}

/// The rms over a run's pushes of their cross-track rms [mm]; NaN without any.
double pushCrossTrack(const json& summary) {
  double squares = 0.0;
  int n = 0;
  if (!summary.contains("pushes") || !summary["pushes"].is_array()) return std::nan("");
  for (const json& p : summary["pushes"]) {
    if (!p["cross_track_rms_mm"].is_number()) continue;
    squares += p["cross_track_rms_mm"].get<double>() * p["cross_track_rms_mm"].get<double>();
    ++n;
  }
  return n > 0 ? std::sqrt(squares / n) : std::nan("");
}

void manipulationTable(std::string& md, const StudyResult& result, const std::vector<Group>& all) {
  md +=
      "| scenario | controller | runs | completed | time to complete [s] | objects done | disturbed | worst final "
      "error [mm] | push cross-track rms [mm] | steps | solve p50 [ms] | solve p99 [ms] | solve max [ms] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Group& g : all) {
    const Scenario& s = result.scenarios[g.scenario];
    if (!isManipulation(s)) continue;
    const Spread total = g.metric("/objects_total");
    md += fmt::format("| {} | {} | {} | {}/{} | {} | {} of {} | {} | {} | {} | {} | {} | {} | {} |\n", s.name,
                      g.controller, g.runs(), g.completedCount(), g.summaries.size(),
                      show(g.metric("/time_to_complete_s"), 1), show(g.metric("/objects_done"), 1),
                      total.count > 0 ? fixed(total.mean, 0) : "n/a", show(g.metric("/disturbed"), 1),
                      show(g.derived(worstFinalError), 2), show(g.derived(pushCrossTrack), 3),
                      show(g.metric("/steps"), 0), show(g.metric("/solve_ms/p50"), 2),
                      show(g.metric("/solve_ms/p99"), 2), show(g.metric("/solve_ms/max"), 2));
  }
}

const Group* find(const std::vector<Group>& all, std::size_t scenario, const char* controller) {
  for (const Group& g : all) {
    if (g.scenario == scenario && g.controller == controller) return &g;
  }
  return nullptr;
}

/// Per scenario: the task's error (rms and max) and the mean power of both controllers, and
/// which one did better.
void comparison(std::string& md, const StudyResult& result, const std::vector<Group>& all) {
  md +=
      "| scenario | error | NMPC rms [mm] | PID rms [mm] | NMPC / PID | NMPC max [mm] | PID max [mm] | NMPC / PID "
      "power [W] | better (rms) |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  int nmpc_wins = 0, pid_wins = 0;
  for (std::size_t s = 0; s < result.scenarios.size(); ++s) {
    const Group* nmpc = find(all, s, "nmpc");
    const Group* pid = find(all, s, "pid");
    if (nmpc == nullptr || pid == nullptr || isManipulation(result.scenarios[s])) continue;
    const bool transport = isTransport(result.scenarios[s]);
    const std::string base = transport ? "/ball_error_mm" : "/droplet_error_mm";
    const Spread n_rms = nmpc->metric((base + "/rms").c_str()), p_rms = pid->metric((base + "/rms").c_str());
    const Spread n_max = nmpc->metric((base + "/max").c_str()), p_max = pid->metric((base + "/max").c_str());
    std::string ratio = "n/a", verdict = "no comparison (a controller has no result)";
    if (n_rms.count > 0 && p_rms.count > 0 && p_rms.mean > 0.0) {
      const double r = n_rms.mean / p_rms.mean;
      ratio = fixed(r, 2);
      if (r < 1.0) {
        verdict = "NMPC, " + fixed(100.0 * (1.0 - r), 0) + " % lower";
        ++nmpc_wins;
      } else {
        verdict = "PID, " + fixed(100.0 * (1.0 - 1.0 / r), 0) + " % lower";
        ++pid_wins;
      }
    }
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} / {} | {} |\n", result.scenarios[s].name,
                      transport ? "ball" : "droplet", show(n_rms, 3), show(p_rms, 3), ratio, show(n_max, 3),
                      show(p_max, 3), show(nmpc->metric("/mean_power_w"), 1), show(pid->metric("/mean_power_w"), 1),
                      verdict);
  }
  md += fmt::format("\nThe NMPC has the lower rms error in {} {}, the PID baseline in {}.\n", nmpc_wins,
                    nmpc_wins == 1 ? "scenario" : "scenarios", pid_wins);
}

void problems(std::string& md, const StudyResult& result) {
  bool any = false;
  for (const StudyRun& run : result.runs) {
    if (run.outcome == RunOutcome::kCompleted) continue;
    if (!any) md += "\n## Runs that failed, stopped early or are missing\n\n";
    any = true;
    md += fmt::format("- {}, {}, seed {}: {}{} (`{}`)\n", result.scenarios[run.scenario].name, run.controller, run.seed,
                      toString(run.outcome), run.message.empty() ? "" : " — " + run.message, run.dir);
  }
}

void plotsSection(std::string& md, const StudyResult& result, const StudyEnvironment& environment) {
  md += "\n## Plots\n\n";
  if (!result.plot_problem.empty()) md += "No plots: " + result.plot_problem + "\n\n";
  if (environment.plots.empty()) {
    if (result.plot_problem.empty()) md += "None were asked for.\n";
    return;
  }
  md +=
      "Per scenario (first seed of each controller; the solve-time histograms cover every seed): "
      "path against the reference, error over time, currents with the limits, solve times.\n\n";
  for (const Scenario& s : result.scenarios) {
    std::string links;
    for (const std::string& file : environment.plots) {
      const std::string stem = std::filesystem::path(file).stem().string();
      if (stem.rfind(s.name + "-", 0) != 0) continue;
      const std::string kind = stem.substr(s.name.size() + 1);
      if (kind.find('-') != std::string::npos) continue;  // another scenario whose name extends this one
      links += fmt::format("{}[{}]({})", links.empty() ? "" : " · ", kind, file);
    }
    if (!links.empty()) md += fmt::format("- {}: {}\n", s.name, links);
  }
  for (const std::string& file : environment.plots) {
    if (std::filesystem::path(file).stem().string().rfind("study-", 0) == 0) md += fmt::format("\n![{0}]({0})\n", file);
  }
}

}  // namespace

std::optional<PaperFigure> paperFigure(const Scenario& scenario) {
  if (scenario.name.rfind("paper-", 0) != 0) return std::nullopt;
  if (scenario.task == TaskKind::kTrack) {
    if (scenario.deformation.mode == control::DeformationMode::kNone) {
      return PaperFigure{"droplet_error_mm", kPaperCircleNoDeformationMm,
                         "IV.B, Fig. 6: without deformation the position errors were generally within 0.6 mm"};
    }
    return PaperFigure{"droplet_error_mm", kPaperCircleDeformedMm,
                       "IV.B, Fig. 6: in the radial or tangential mode errors were typically in the range of 0.9 mm"};
  }
  if (scenario.name.find("line") != std::string::npos) {
    return PaperFigure{"ball_error_mm", kPaperBallLineMm,
                       "IV.D, Fig. 8(c): the ball along a 20 mm line, error typically within 0.6 mm"};
  }
  if (scenario.name.find("circle") != std::string::npos) {
    return PaperFigure{"ball_error_mm", kPaperBallCircleMm,
                       "IV.D, Fig. 8(f): the ball two laps of a 25 mm circle in 75 s, error typically within 1 mm"};
  }
  return std::nullopt;
}

Spread spreadOf(const std::vector<double>& values) {
  Spread s;
  double sum = 0.0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++s.count;
    sum += v;
  }
  if (s.count == 0) return s;
  s.mean = sum / s.count;
  if (s.count > 1) {
    double squares = 0.0;
    for (double v : values) {
      if (std::isfinite(v)) squares += (v - s.mean) * (v - s.mean);
    }
    s.stddev = std::sqrt(squares / (s.count - 1));
  }
  return s;
}

/// Which simulated rig the runs ran on: the study's --profile, or each scenario's own.
void profileLine(std::string& md, const StudyResult& result, const StudyOptions& options) {
  if (options.profile) {
    md += fmt::format("Plant profile: {0} (`--profile {0}`) for every run (docs/plant.md).\n\n",
                      toString(*options.profile));
    return;
  }
  std::string parts;
  for (const std::string& name : plantProfileNames()) {
    std::string scenarios;
    for (const Scenario& s : result.scenarios) {
      if (toString(s.profile) == name) scenarios += (scenarios.empty() ? "" : ", ") + s.name;
    }
    if (!scenarios.empty()) parts += (parts.empty() ? "" : "; ") + name + " for " + scenarios;
  }
  md += fmt::format("Plant profile: each scenario's own `plant.profile` (docs/plant.md): {}.\n\n", parts);
}

std::string studyReport(const StudyResult& result, const StudyOptions& options, const StudyEnvironment& environment) {
  const std::vector<Group> all = groups(result, options);
  std::string md = "# NMPC vs PID study\n\n";
  md += fmt::format("`{}`\n\n", options.command_line.empty() ? "ferro study" : options.command_line);
  if (!environment.interrupted_by.empty()) {
    md += fmt::format(
        "**Interrupted** by {}: runs under way were stopped, runs not started were not run, and the "
        "plots may be missing; the tables cover only what ran.\n\n",
        environment.interrupted_by);
  }
  int completed = 0, stopped = 0;
  for (const StudyRun& run : result.runs) {
    completed += run.outcome == RunOutcome::kCompleted ? 1 : 0;
    stopped += run.outcome == RunOutcome::kStopped ? 1 : 0;
  }
  md += fmt::format(
      "{} runs ({} scenarios × {} controllers × {} seeds): {} completed, {} stopped early, {} failed or not run. "
      "Camera {}; {} runs at a time on {} cores; load average {} at the start, {} at the end; {} s; {}; ferro {}.\n\n",
      result.runs.size(), result.scenarios.size(), options.controllers.size(), options.seeds, completed, stopped,
      result.failed(), options.camera ? "in the loop" : "off (--no-camera)", options.jobs, environment.cores,
      fixed(environment.load_start, 2), fixed(environment.load_end, 2), fixed(environment.wall_s, 0), environment.date,
      ferroVersion());
  profileLine(md, result, options);
  if (options.budget == mpc::BudgetMode::kVirtual) {
    md +=
        "Solver budget: virtual (`--budget virtual`): each solve may do the work that takes its budget on the "
        "reference machine, whatever the load here, so every number below but the timing is the same on a quiet "
        "and on a busy machine (docs/nmpc.md).\n\n";
  } else {
    md += "Solver budget: wall clock (`--budget wall`): how far each solve got depended on this machine's load.";
    if (environment.load_max > environment.cores) {
      md += fmt::format(
          " **Warning: the load average reached {} on {} cores**: the NMPC's results are likely worse than on a quiet "
          "machine; run again with `--budget virtual`, or on a quiet machine.",
          fixed(environment.load_max, 2), environment.cores);
    }
    md += "\n\n";
  }
  md +=
      "Values are the mean ± sample standard deviation over the seeds (each seed changes the plant's "
      "disturbances, calibration error and camera noise). Errors are measured on the plant's true state after "
      "the settle time: droplet error = distance to the time-parameterised reference, ball error = distance from the "
      "ball to the path. \"paper\" is the bound the paper's errors generally stayed within (per axis, read off "
      "Fig. 6 and Fig. 8); compare it with the per-axis max (the largest error along x or y, as Fig. 6 plots them) "
      "and, for the ball, the max column. Timing is inflated by the parallel runs and the "
      "load: `ferro bench` measures it alone.\n";

  bool any_track = false, any_transport = false, any_manipulation = false;
  for (const Scenario& s : result.scenarios) {
    (isManipulation(s) ? any_manipulation : isTransport(s) ? any_transport : any_track) = true;
  }
  if (any_track) {
    md += "\n## Droplet tracking\n\n";
    trackTable(md, result, all);
    md += fmt::format(
        "\n{} Deadline misses: cycles longer than the rig's cycle on this machine's wall clock (timing, "
        "like the solve times).\n",
        kFallbackLegend);
  }
  if (any_transport) {
    md += "\n## Ball transport\n\n";
    transportTable(md, result, all);
    md += fmt::format("\n{}\n", kFallbackLegend);
  }
  if (any_manipulation) {
    md += "\n## Manipulation tasks\n\n";
    manipulationTable(md, result, all);
    md +=
        "\nBoth controllers under the same task layer (docs/tasks.md): completed = every object the task is about "
        "in its goal at the end; disturbed = objects moved more than 0.5 mm while no step was meant to move them; "
        "worst final error = the largest of those objects' errors at the end (outside its region, from its target, "
        "the gap it lacks); push cross-track = the pushed objects' distance from their pushes' paths.\n";
  }
  if (find(all, 0, "nmpc") != nullptr && find(all, 0, "pid") != nullptr) {
    md += "\n## Where the NMPC beats the PID baseline, and where it loses\n\n";
    comparison(md, result, all);
  }
  md += sweepReport(result, options);
  problems(md, result);

  md += "\n## The paper's figures\n\n";
  bool any_figure = false;
  for (const Scenario& s : result.scenarios) {
    const std::optional<PaperFigure> figure = paperFigure(s);
    if (!figure) continue;
    any_figure = true;
    md += fmt::format("- {}: {}.\n", s.name, figure->source);
  }
  if (!any_figure) md += "None of these scenarios is one of the paper's experiments.\n";
  plotsSection(md, result, environment);
  return md;
}

}  // namespace ferro::app
