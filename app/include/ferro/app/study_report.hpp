#pragma once
// DIR/report.md of `ferro study`: per scenario and controller the mean and spread over seeds
// of the summary metrics, beside the paper's reported figures; where the NMPC beats the PID
// baseline and where it loses; the failed runs; the plots.

#include <optional>
#include <string>
#include <vector>

#include "ferro/app/scenario.hpp"
#include "ferro/app/study.hpp"

namespace ferro::app {

/// What the paper reports for one of its experiments (section IV): the bound its errors
/// "generally" or "typically" stayed within, read off per-axis error plots (Fig. 6, Fig. 8).
struct PaperFigure {
  /// The summary metric it compares with: "droplet_error_mm" or "ball_error_mm".
  std::string metric;
  double error_mm = 0.0;
  /// Where the figure comes from, for the report's notes.
  std::string source;
};

/// The paper's figure for a paper scenario (name starting with `paper-`): circles 0.6 mm
/// without deformation and 0.9 mm with (IV.B, Fig. 6); the ball along a line 0.6 mm, around a
/// circle 1 mm (IV.D, Fig. 8). None for other scenarios.
std::optional<PaperFigure> paperFigure(const Scenario& scenario);

/// Mean and sample standard deviation of the finite values; count 0 when there are none.
struct Spread {
  int count = 0;
  double mean = 0.0;
  double stddev = 0.0;
};
Spread spreadOf(const std::vector<double>& values);

struct StudyEnvironment {
  unsigned cores = 0;
  double load_start = 0.0;
  double load_end = 0.0;
  /// The highest load average seen: at the start, the end, and at every run's start and end
  /// (the runs' provenance).
  double load_max = 0.0;
  /// When the study ran (UTC, ISO 8601).
  std::string date;
  double wall_s = 0.0;
  /// Plot files, relative to the study's directory.
  std::vector<std::string> plots;
  /// The signal that stopped the study ("SIGINT"); empty when it ran to its end.
  std::string interrupted_by;
};

std::string studyReport(const StudyResult& result, const StudyOptions& options, const StudyEnvironment& environment);

}  // namespace ferro::app
