#include "ferro/app/measurement_csv.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "ferro/app/csv.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/input_file.hpp"

namespace ferro::app {
namespace {

constexpr double kMm = 1e-3;
constexpr double kMt = 1e-3;
/// Generous bound on a probe's position [mm]: a metre from the centre is far outside any
/// rig, and catches metres typed as millimetres (the fit's grid grows with the area).
constexpr double kMaxCoordinateMm = 1000.0;

enum Column { kX, kY, kCoil, kCurrent, kBx, kBy, kDbxDx, kDbxDy, kDbyDx, kDbyDy, kColumnCount };
const std::array<const char*, kColumnCount> kNames{
    "x_mm",  "y_mm",           "coil",           "current_a",      "bx_mt",
    "by_mt", "dbx_dx_t_per_m", "dbx_dy_t_per_m", "dby_dx_t_per_m", "dby_dy_t_per_m"};
constexpr int kRequiredColumns = kDbxDx;

/// Positions to the nanometre [mm], far below any probe's placement, so that grid coordinates
/// read as the round numbers they are (+ 0.0: no "-0.000000").
std::string position(double v_m) { return fmt::format("{:.6f}", v_m / kMm + 0.0); }

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(int line, const std::string& problem) const {
    throw ConfigError(file_, "", fmt::format("line {}: {}", line, problem));
  }

  /// Column positions from the header; -1 for an absent optional column.
  std::array<int, kColumnCount> header(const std::string& text) const {
    std::array<int, kColumnCount> where;
    where.fill(-1);
    const std::vector<std::string> fields = splitTrimmedCsvLine(text);
    for (size_t i = 0; i < fields.size(); ++i) {
      int known = -1;
      for (int c = 0; c < kColumnCount; ++c) {
        if (fields[i] == kNames[static_cast<size_t>(c)]) known = c;
      }
      if (known < 0) fail(1, "unknown column " + quoteExcerpt(fields[i]) + " (expected " + expectedColumns() + ")");
      if (where[static_cast<size_t>(known)] >= 0) fail(1, "column " + quoteExcerpt(fields[i]) + " appears twice");
      where[static_cast<size_t>(known)] = static_cast<int>(i);
    }
    for (int c = 0; c < kRequiredColumns; ++c) {
      if (where[static_cast<size_t>(c)] < 0) {
        fail(1, fmt::format("missing column '{}' (expected {})", kNames[static_cast<size_t>(c)], expectedColumns()));
      }
    }
    int gradients = 0;
    for (int c = kRequiredColumns; c < kColumnCount; ++c) gradients += where[static_cast<size_t>(c)] >= 0 ? 1 : 0;
    if (gradients != 0 && gradients != kColumnCount - kRequiredColumns) {
      fail(
          1,
          "expected all four gradient columns (dbx_dx_t_per_m, dbx_dy_t_per_m, dby_dx_t_per_m, dby_dy_t_per_m) or none");
    }
    return where;
  }

  double finite(const std::string& text, int line, int column) const {
    const std::optional<double> value = csvNumber(text);
    if (!value) {
      fail(line, fmt::format("column '{}': expected a finite number, got {}", kNames[static_cast<size_t>(column)],
                             quoteExcerpt(text)));
    }
    return *value;
  }

  int coil(const std::string& text, int line) const {
    const double value = finite(text, line, kCoil);
    if (value != std::floor(value) || value < 1 || value > kNumCoils) {
      fail(line, fmt::format("column 'coil': expected a coil number 1..{}, got {}", kNumCoils, quoteExcerpt(text)));
    }
    return static_cast<int>(value) - 1;
  }

 private:
  static std::string expectedColumns() {
    std::string list;
    for (int c = 0; c < kRequiredColumns; ++c) list += (c ? "," : "") + std::string(kNames[static_cast<size_t>(c)]);
    return list + " and optionally the four gradient columns";
  }

  std::string file_;
};

}  // namespace

std::vector<FieldSample> readMeasurements(const std::string& file, const MeasurementCsvSettings& settings) {
  return parseMeasurements(readInputFile(file, bounds::kMaxInputFileBytes), file, settings);
}

std::vector<FieldSample> parseMeasurements(const std::string& text_in, const std::string& file,
                                           const MeasurementCsvSettings& settings) {
  if (text_in.size() > bounds::kMaxInputFileBytes) {
    throw ConfigError(file, "", fmt::format("is over {} bytes, the most accepted", bounds::kMaxInputFileBytes));
  }
  requireTextFile(text_in, file);
  std::istringstream in(text_in);
  const Reader reader(file);
  std::string text;
  if (!std::getline(in, text) || trimmedCsvField(text).empty())
    reader.fail(1, "expected the header x_mm,y_mm,coil,current_a,bx_mt,by_mt");
  const std::array<int, kColumnCount> where = reader.header(text);
  const bool gradients = where[kDbxDx] >= 0;
  size_t columns = 0;
  for (int w : where) columns += w >= 0 ? 1 : 0;

  struct Seen {
    int line;
    double current_a;
    Vec2 field_t;
  };
  std::map<std::tuple<double, double, int>, Seen> seen;
  std::vector<FieldSample> samples;
  for (int line = 2; std::getline(in, text); ++line) {
    if (trimmedCsvField(text).empty()) continue;
    const std::vector<std::string> f = splitTrimmedCsvLine(text);
    if (f.size() != columns) {
      reader.fail(line, fmt::format("expected {} fields, got {}", columns, f.size()));
    }
    if (samples.size() == bounds::kMaxMeasurementRows) {
      reader.fail(line, fmt::format("more than {} rows; no fit needs that many", bounds::kMaxMeasurementRows));
    }
    auto value = [&](int c) { return reader.finite(f[static_cast<size_t>(where[static_cast<size_t>(c)])], line, c); };
    FieldSample s;
    s.position = Vec2(value(kX), value(kY)) * kMm;
    if (s.position.cwiseAbs().maxCoeff() > kMaxCoordinateMm * kMm) {
      reader.fail(line, fmt::format("expected positions within {} mm of the centre, got ({}, {}) mm", kMaxCoordinateMm,
                                    s.position.x() / kMm, s.position.y() / kMm));
    }
    s.coil = reader.coil(f[static_cast<size_t>(where[kCoil])], line);
    s.current_a = value(kCurrent);
    if (s.current_a == 0.0)
      reader.fail(line, "column 'current_a': expected a non-zero current (the fit is per ampere)");
    s.field_t = Vec2(value(kBx), value(kBy)) * kMt;
    if (gradients) {
      Mat2 g;
      g << value(kDbxDx), value(kDbxDy), value(kDbyDx), value(kDbyDy);
      s.gradient_t_per_m = g;
    }
    const auto key = std::make_tuple(s.position.x(), s.position.y(), s.coil);
    const auto [it, fresh] = seen.emplace(key, Seen{line, s.current_a, s.field_t});
    if (!fresh) {
      const Seen& first = it->second;
      const double scale = std::max(std::abs(first.current_a), std::abs(s.current_a));
      const double spread = (first.field_t / first.current_a - s.field_t / s.current_a).norm() * scale;
      if (spread > settings.repeat_tolerance_t) {
        reader.fail(line, fmt::format("repeats the point ({}, {}) mm of coil {} from line {} with a field {} mT apart "
                                      "(repeats may differ by at most {} mT)",
                                      s.position.x() / kMm, s.position.y() / kMm, s.coil + 1, first.line, spread / kMt,
                                      settings.repeat_tolerance_t / kMt));
      }
    }
    samples.push_back(s);
  }
  if (samples.empty()) reader.fail(2, "expected at least one measurement row after the header");
  return samples;
}

void writeMeasurements(const std::string& file, const std::vector<FieldSample>& samples, bool with_gradients) {
  std::ofstream out(file);
  if (!out) throw ConfigError(file, "", "cannot write the measurement file");
  const int columns = with_gradients ? kColumnCount : kRequiredColumns;
  for (int c = 0; c < columns; ++c) fmt::print(out, "{}{}", c ? "," : "", kNames[static_cast<size_t>(c)]);
  fmt::print(out, "\n");
  for (const FieldSample& s : samples) {
    // Shortest text that reads back as the same double: the file round-trips.
    fmt::print(out, "{},{},{},{},{},{}", position(s.position.x()), position(s.position.y()), s.coil + 1, s.current_a,
               s.field_t.x() / kMt, s.field_t.y() / kMt);
    if (with_gradients) {
      if (!s.gradient_t_per_m) throw std::invalid_argument("writeMeasurements: a sample has no gradient");
      const Mat2& g = *s.gradient_t_per_m;
      fmt::print(out, ",{},{},{},{}", g(0, 0), g(0, 1), g(1, 0), g(1, 1));
    }
    fmt::print(out, "\n");
  }
  out.flush();
  if (!out) throw ConfigError(file, "", "cannot write the measurement file");
}

}  // namespace ferro::app
