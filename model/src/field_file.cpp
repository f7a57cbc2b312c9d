#include "ferro/model/field_file.hpp"

#include <fstream>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ostream.h>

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

std::string coilKey(int coil) { return fmt::format("coil_{}", coil + 1); }

}  // namespace

namespace {

CalibratedFieldMap parseFieldSection(YamlSection root) {
  root.choice("format", {kFormat});
  const int degree = root.integer("degree", 0, 100);
  if (degree != kSplineDegree) {
    root.fail("degree", fmt::format("expected {} (Ferro evaluates quintic B-splines), got {}", kSplineDegree, degree));
  }
  SplineGrid grid;
  grid.origin = root.vec2("origin_mm", -kMaxCoordMm, kMaxCoordMm) * kMm;
  grid.spacing_m = root.number("knot_spacing_mm", 1e-3, kMaxCoordMm) * kMm;
  const std::vector<int> intervals = root.integers("intervals", 1, kMaxIntervals);
  if (intervals.size() != 2) {
    root.fail("intervals", fmt::format("expected [along x, along y], got {} numbers", intervals.size()));
  }
  grid.intervals_x = intervals[0];
  grid.intervals_y = intervals[1];
  if (static_cast<long>(grid.intervals_x) * grid.intervals_y > bounds::kMaxFitCells) {
    root.fail("intervals", fmt::format("expected at most {} knot cells in all, got {} x {}", bounds::kMaxFitCells,
                                       grid.intervals_x, grid.intervals_y));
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
        coil.fail(keys[row],
                  fmt::format("expected (intervals[0] + {0}) x (intervals[1] + {0}) = {1} coefficients, got {2}",
                              kSplineDegree, count, values.size()));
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
  // Numbers are written as the shortest text that reads back as the same double ("{}").
  const SplineGrid& grid = map.grid();
  fmt::print(out, "# Calibrated field map of {} coils (docs/calibration.md). Units are in the key names.\n", kNumCoils);
  for (const std::string& line : comment) fmt::print(out, "# {}\n", line);
  fmt::print(out, "format: {}\n", kFormat);
  fmt::print(out, "degree: {}   # uniform tensor-product B-splines\n", kSplineDegree);
  fmt::print(out, "origin_mm: [{}, {}]   # lower-left corner of the spline rectangle\n", grid.origin.x() / kMm,
             grid.origin.y() / kMm);
  fmt::print(out, "knot_spacing_mm: {}\n", grid.spacing_m / kMm);
  fmt::print(out, "intervals: [{}, {}]   # knot intervals along x and y\n", grid.intervals_x, grid.intervals_y);
  fmt::print(out,
             "# Where the map is valid (FieldMap::contains), counter-clockwise; outside it the controllers stop.\n");
  fmt::print(out, "region_mm:\n");
  for (const Vec2& v : map.region().vertices()) fmt::print(out, "  - [{}, {}]\n", v.x() / kMm, v.y() / kMm);
  fmt::print(out,
             "# Per coil, the unit-current field's coefficients, x-major: index jx * (intervals[1] + {}) + jy, one jx "
             "per line.\n",
             kSplineDegree);
  const int per_row = grid.basisY();
  for (int c = 0; c < kNumCoils; ++c) {
    fmt::print(out, "{}:\n", coilKey(c));
    const char* keys[2] = {"bx_mt_per_a", "by_mt_per_a"};
    for (int row = 0; row < 2; ++row) {
      fmt::print(out, "  {}: [", keys[row]);
      for (int j = 0; j < grid.coefficientCount(); ++j) {
        fmt::print(out, "{}{}{}", j > 0 ? "," : "", j % per_row == 0 ? "\n    " : " ",
                   map.coefficients()[static_cast<size_t>(j)](row, c) / kMt);
      }
      fmt::print(out, "]\n");
    }
  }
  out.flush();
  if (!out) throw ConfigError(file, "", "cannot write the file");
}

}  // namespace ferro
