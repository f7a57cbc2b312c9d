#include "ferro/app/current_sequence_csv.hpp"

#include <optional>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "ferro/app/csv.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/input_file.hpp"

namespace ferro::app {
namespace {

const char* const kHeader = "t_s,i1_a,i2_a,i3_a,i4_a,i5_a";
constexpr int kColumns = 1 + kNumCoils;
/// A row per cycle of the longest run Ferro accepts is the most a sequence can use.
constexpr long kMaxRows = bounds::kMaxRunCycles;

std::string columnName(int column) { return column == 0 ? "t_s" : fmt::format("i{}_a", column); }

}  // namespace

hardware::CurrentSchedule readCurrentSequence(const std::string& file, double max_current_a) {
  return parseCurrentSequence(readInputFile(file, ferro::bounds::kMaxInputFileBytes), file, max_current_a);
}

hardware::CurrentSchedule parseCurrentSequence(const std::string& text, const std::string& label,
                                               double max_current_a) {
  requireTextFile(text, label);
  const auto fail = [&label](int line, const std::string& problem) {
    throw ConfigError(label, "", fmt::format("line {}: {}", line, problem));
  };
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || trimmedCsvField(line) != kHeader) {
    fail(1, fmt::format("expected the header {}, got {}", kHeader, quoteExcerpt(trimmedCsvField(line))));
  }
  std::vector<hardware::CurrentStep> steps;
  int last_line = 1;
  for (int number = 2; std::getline(in, line); ++number) {
    if (trimmedCsvField(line).empty()) continue;
    const std::vector<std::string> f = splitTrimmedCsvLine(line);
    if (f.size() != static_cast<std::size_t>(kColumns)) {
      fail(number, fmt::format("expected {} fields, got {}", kColumns, f.size()));
    }
    if (static_cast<long>(steps.size()) == kMaxRows) fail(number, fmt::format("more than {} rows", kMaxRows));
    double values[kColumns];
    for (int c = 0; c < kColumns; ++c) {
      const std::optional<double> value = csvNumber(f[static_cast<std::size_t>(c)]);
      if (!value) {
        fail(number, fmt::format("column '{}': expected a finite number, got {}", columnName(c),
                                 quoteExcerpt(f[static_cast<std::size_t>(c)])));
      }
      values[c] = *value;
    }
    hardware::CurrentStep step;
    step.start_s = values[0];
    if (step.start_s < 0.0) fail(number, fmt::format("column 't_s': expected a time >= 0, got {} s", step.start_s));
    if (!steps.empty() && step.start_s <= steps.back().start_s) {
      fail(number, fmt::format("column 't_s': {} s does not come after the row before ({} s)", step.start_s,
                               steps.back().start_s));
    }
    for (int c = 0; c < kNumCoils; ++c) {
      step.currents(c) = values[c + 1];
      if (std::abs(step.currents(c)) > max_current_a) {
        fail(number, fmt::format("column '{}': {} A is beyond the rig's limit of {} A", columnName(c + 1),
                                 step.currents(c), max_current_a));
      }
    }
    steps.push_back(step);
    last_line = number;
  }
  if (steps.size() < 2) fail(last_line + 1, "expected at least two rows: the steps, then the row that ends them");
  if (!steps.back().currents.isZero(0.0)) {
    fail(last_line, "the last row ends the sequence, so its currents must be zero (add a row of zeros after it)");
  }
  const double end_s = steps.back().start_s;
  steps.pop_back();
  return hardware::CurrentSchedule(std::move(steps), end_s, max_current_a);
}

}  // namespace ferro::app
