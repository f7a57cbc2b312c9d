#include "ferro/model/field_file.hpp"

#include <charconv>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/yaml_section.hpp"

namespace ferro {
namespace {

constexpr double kMm = 1e-3;
constexpr double kMt = 1e-3;
constexpr const char* kFormat = "ferro-field-map-v1";
/// Generous bounds on what a file may say, to catch nonsense and unit slips, not to judge fits.
constexpr double kMaxCoordMm = 1e4;
constexpr double kMaxCoefficientMtPerA = 1e9;
constexpr int kMaxIntervals = 10000;

std::string coilKey(int coil) { return "coil_" + std::to_string(coil + 1); }

/// The shortest text that reads back as the same double.
std::string number(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof(buffer), v).ptr;
  return std::string(buffer, end);
}

}  // namespace

namespace {

CalibratedFieldMap parseFieldSection(YamlSection root) {
  root.choice("format", {kFormat});
  const int degree = root.integer("degree", 0, 100);
  if (degree != kSplineDegree) {
    root.fail("degree", "expected " + std::to_string(kSplineDegree) + " (Ferro evaluates quintic B-splines), got " +
                            std::to_string(degree));
  }
  SplineGrid grid;
  grid.origin = root.vec2("origin_mm", -kMaxCoordMm, kMaxCoordMm) * kMm;
  grid.spacing_m = root.number("knot_spacing_mm", 1e-3, kMaxCoordMm) * kMm;
  const std::vector<int> intervals = root.integers("intervals", 1, kMaxIntervals);
  if (intervals.size() != 2) root.fail("intervals", "expected [along x, along y], got " + std::to_string(intervals.size()) + " numbers");
  grid.intervals_x = intervals[0];
  grid.intervals_y = intervals[1];
  if (static_cast<long>(grid.intervals_x) * grid.intervals_y > bounds::kMaxFitCells) {
    root.fail("intervals", "expected at most " + std::to_string(bounds::kMaxFitCells) + " knot cells in all, got " +
                               std::to_string(grid.intervals_x) + " x " + std::to_string(grid.intervals_y));
  }

  std::vector<Vec2> vertices = root.points("region_mm", -kMaxCoordMm, kMaxCoordMm);
  for (Vec2& v : vertices) v *= kMm;
  std::optional<ConvexPolygon> region;
  try {
    region.emplace(std::move(vertices));
  } catch (const std::invalid_argument& e) {
    root.fail("region_mm", std::string("expected a convex counter-clockwise polygon: ") + e.what());
  }

  const size_t count = static_cast<size_t>(grid.coefficientCount());
  std::vector<FieldMatrix> coefficients(count, FieldMatrix::Zero());
  for (int c = 0; c < kNumCoils; ++c) {
    YamlSection coil = root.section(coilKey(c));
    const char* keys[2] = {"bx_mt_per_a", "by_mt_per_a"};
    for (int row = 0; row < 2; ++row) {
      const std::vector<double> values = coil.numbers(keys[row], -kMaxCoefficientMtPerA, kMaxCoefficientMtPerA);
      if (values.size() != count) {
        coil.fail(keys[row], "expected (intervals[0] + " + std::to_string(kSplineDegree) + ") x (intervals[1] + " +
                                 std::to_string(kSplineDegree) + ") = " + std::to_string(count) + " coefficients, got " +
                                 std::to_string(values.size()));
      }
      for (size_t j = 0; j < count; ++j) coefficients[j](row, c) = values[j] * kMt;
    }
    coil.finish();
  }
  root.finish();
  try {
    return CalibratedFieldMap(grid, std::move(coefficients), std::move(*region));
  } catch (const std::invalid_argument& e) {
    root.fail("region_mm", std::string("does not fit the spline grid: ") + e.what());
  }
}

}  // namespace

CalibratedFieldMap loadFieldFile(const std::string& file) { return parseFieldSection(YamlSection::fromFile(file)); }

CalibratedFieldMap parseFieldFile(const std::string& yaml_text, const std::string& label) {
  return parseFieldSection(YamlSection::fromText(yaml_text, label));
}

void saveFieldFile(const std::string& file, const CalibratedFieldMap& map, const std::vector<std::string>& comment) {
  std::ofstream out(file);
  if (!out) throw ConfigError(file, "", "cannot write the file");
  const SplineGrid& grid = map.grid();
  out << "# Calibrated field map of " << kNumCoils << " coils (docs/calibration.md). Units are in the key names.\n";
  for (const std::string& line : comment) out << "# " << line << "\n";
  out << "format: " << kFormat << "\n";
  out << "degree: " << kSplineDegree << "   # uniform tensor-product B-splines\n";
  out << "origin_mm: [" << number(grid.origin.x() / kMm) << ", " << number(grid.origin.y() / kMm)
      << "]   # lower-left corner of the spline rectangle\n";
  out << "knot_spacing_mm: " << number(grid.spacing_m / kMm) << "\n";
  out << "intervals: [" << grid.intervals_x << ", " << grid.intervals_y << "]   # knot intervals along x and y\n";
  out << "# Where the map is valid (FieldMap::contains), counter-clockwise; outside it the controllers stop.\n";
  out << "region_mm:\n";
  for (const Vec2& v : map.region().vertices()) out << "  - [" << number(v.x() / kMm) << ", " << number(v.y() / kMm) << "]\n";
  out << "# Per coil, the unit-current field's coefficients, x-major: index jx * (intervals[1] + " << kSplineDegree
      << ") + jy, one jx per line.\n";
  const int per_row = grid.basisY();
  for (int c = 0; c < kNumCoils; ++c) {
    out << coilKey(c) << ":\n";
    const char* keys[2] = {"bx_mt_per_a", "by_mt_per_a"};
    for (int row = 0; row < 2; ++row) {
      out << "  " << keys[row] << ": [";
      for (int j = 0; j < grid.coefficientCount(); ++j) {
        if (j > 0) out << ",";
        if (j % per_row == 0) out << "\n    ";
        else out << " ";
        out << number(map.coefficients()[static_cast<size_t>(j)](row, c) / kMt);
      }
      out << "]\n";
    }
  }
  out.flush();
  if (!out) throw ConfigError(file, "", "cannot write the file");
}

}  // namespace ferro
