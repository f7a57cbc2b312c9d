#include "ferro/app/motion_log.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "ferro/app/csv.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/input_file.hpp"

namespace ferro::app {
namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;

enum Column { kTime, kX, kY, kI1, kI2, kI3, kI4, kI5, kColumnCount };
const std::array<const char*, kColumnCount> kNames{"t_s",  "droplet_x_mm", "droplet_y_mm", "i1_a",
                                                   "i2_a", "i3_a",         "i4_a",         "i5_a"};

double finite(const std::string& file, int line, const char* column, const std::string& text) {
  const std::optional<double> value = csvNumber(text);
  if (!value) {
    throw ConfigError(
        file, "",
        fmt::format("line {}: column '{}': expected a finite number, got {}", line, column, quoteExcerpt(text)));
  }
  return *value;
}

}  // namespace

std::vector<MotionSample> readMotionLog(const std::string& file) {
  return parseMotionLog(readInputFile(file, bounds::kMaxLogFileBytes), file);
}

std::vector<MotionSample> parseMotionLog(const std::string& text, const std::string& file) {
  if (text.size() > bounds::kMaxLogFileBytes) {
    throw ConfigError(file, "", fmt::format("is over {} bytes, the most accepted", bounds::kMaxLogFileBytes));
  }
  requireTextFile(text, file);
  std::istringstream in(text);
  std::string line_text;
  if (!std::getline(in, line_text)) throw ConfigError(file, "", "line 1: expected the header of a run's log.csv");
  // A log that went through a Windows editor ends its lines in CR LF.
  const auto line_of = [](std::string& raw) -> std::string_view {
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    return raw;
  };
  const std::vector<std::string> header = splitCsvLine(line_of(line_text));
  std::array<int, kColumnCount> where;
  where.fill(-1);
  int lost_column = -1, sigma_column = -1, angle_column = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    for (int c = 0; c < kColumnCount; ++c) {
      if (header[i] == kNames[static_cast<std::size_t>(c)]) where[static_cast<std::size_t>(c)] = static_cast<int>(i);
    }
    if (header[i] == "lost") lost_column = static_cast<int>(i);
    if (header[i] == "droplet_sigma") sigma_column = static_cast<int>(i);
    if (header[i] == "droplet_angle_deg") angle_column = static_cast<int>(i);
  }
  for (int c = 0; c < kColumnCount; ++c) {
    if (where[static_cast<std::size_t>(c)] < 0) {
      throw ConfigError(file, "",
                        fmt::format("line 1: missing column '{}' (expected a log.csv of ferro sim or ferro rig: "
                                    "t_s, droplet_x_mm, droplet_y_mm, i1_a .. i5_a)",
                                    kNames[static_cast<std::size_t>(c)]));
    }
  }
  std::vector<MotionSample> samples;
  for (int line = 2; std::getline(in, line_text); ++line) {
    if (line_of(line_text).empty()) continue;
    const std::vector<std::string> f = splitCsvLine(line_text);
    if (f.size() != header.size()) {
      throw ConfigError(file, "", fmt::format("line {}: expected {} fields, got {}", line, header.size(), f.size()));
    }
    if (static_cast<long>(samples.size()) > bounds::kMaxRunCycles) {
      throw ConfigError(
          file, "", fmt::format("line {}: more than {} cycles, the longest run there is", line, bounds::kMaxRunCycles));
    }
    const auto field = [&](int c) -> const std::string& {
      return f[static_cast<std::size_t>(where[static_cast<std::size_t>(c)])];
    };
    MotionSample s;
    s.t_s = finite(file, line, kNames[kTime], field(kTime));
    if (!samples.empty() && !(s.t_s > samples.back().t_s)) {
      throw ConfigError(file, "",
                        fmt::format("line {}: column 't_s': expected times that increase, got {} after {:.4g}", line,
                                    quoteExcerpt(field(kTime)), samples.back().t_s));
    }
    const bool lost = lost_column >= 0 && f[static_cast<std::size_t>(lost_column)] == "1";
    s.seen = !lost && !field(kX).empty() && !field(kY).empty();
    if (s.seen) {
      s.position = Vec2(finite(file, line, kNames[kX], field(kX)), finite(file, line, kNames[kY], field(kY))) * kMm;
      // The shape, when the log has it: the drag depends on it.
      if (sigma_column >= 0 && angle_column >= 0) {
        s.sigma = finite(file, line, "droplet_sigma", f[static_cast<std::size_t>(sigma_column)]);
        s.axis_angle_rad = finite(file, line, "droplet_angle_deg", f[static_cast<std::size_t>(angle_column)]) * kDeg;
        if (s.sigma < 1.0) {
          throw ConfigError(file, "",
                            fmt::format("line {}: column 'droplet_sigma': expected an aspect ratio >= 1, got {}", line,
                                        quoteExcerpt(f[static_cast<std::size_t>(sigma_column)])));
        }
      }
    }
    for (int i = 0; i < kNumCoils; ++i)
      s.currents[i] = finite(file, line, kNames[static_cast<std::size_t>(kI1 + i)], field(kI1 + i));
    samples.push_back(s);
  }
  if (samples.empty()) throw ConfigError(file, "", "line 2: expected at least one cycle after the header");
  return samples;
}

}  // namespace ferro::app
