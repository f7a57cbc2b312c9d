#include "ferro/app/current_sequence_csv.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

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

std::string trimmed(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return {};
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream stream(line);
  for (std::string field; std::getline(stream, field, ',');) out.push_back(trimmed(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string columnName(int column) { return column == 0 ? "t_s" : "i" + std::to_string(column) + "_a"; }

}  // namespace

hardware::CurrentSchedule readCurrentSequence(const std::string& file, double max_current_a) {
  return parseCurrentSequence(readInputFile(file, ferro::bounds::kMaxInputFileBytes), file, max_current_a);
}

hardware::CurrentSchedule parseCurrentSequence(const std::string& text, const std::string& label,
                                               double max_current_a) {
  requireTextFile(text, label);
  const auto fail = [&label](int line, const std::string& problem) {
    throw ConfigError(label, "", "line " + std::to_string(line) + ": " + problem);
  };
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || trimmed(line) != kHeader) {
    fail(1, std::string("expected the header ") + kHeader + ", got " + quoteExcerpt(trimmed(line)));
  }
  std::vector<hardware::CurrentStep> steps;
  int last_line = 1;
  for (int number = 2; std::getline(in, line); ++number) {
    if (trimmed(line).empty()) continue;
    const std::vector<std::string> f = fields(line);
    if (f.size() != static_cast<std::size_t>(kColumns)) {
      fail(number, "expected " + std::to_string(kColumns) + " fields, got " + std::to_string(f.size()));
    }
    if (static_cast<long>(steps.size()) == kMaxRows) fail(number, "more than " + std::to_string(kMaxRows) + " rows");
    double values[kColumns];
    for (int c = 0; c < kColumns; ++c) {
      const char* begin = f[static_cast<std::size_t>(c)].c_str();
      char* end = nullptr;
      values[c] = std::strtod(begin, &end);
      if (f[static_cast<std::size_t>(c)].empty() || *end != '\0' || !std::isfinite(values[c])) {
        fail(number, "column '" + columnName(c) + "': expected a finite number, got " +
                         quoteExcerpt(f[static_cast<std::size_t>(c)]));
      }
    }
    hardware::CurrentStep step;
    step.start_s = values[0];
    if (step.start_s < 0.0) fail(number, "column 't_s': expected a time >= 0, got " + messageNumber(step.start_s) + " s");
    if (!steps.empty() && step.start_s <= steps.back().start_s) {
      fail(number, "column 't_s': " + messageNumber(step.start_s) + " s does not come after the row before (" +
                       messageNumber(steps.back().start_s) + " s)");
    }
    for (int c = 0; c < kNumCoils; ++c) {
      step.currents(c) = values[c + 1];
      if (std::abs(step.currents(c)) > max_current_a) {
        fail(number, "column '" + columnName(c + 1) + "': " + messageNumber(step.currents(c)) +
                         " A is beyond the rig's limit of " + messageNumber(max_current_a) + " A");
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
