#include "ferro/app/calibrate.hpp"

#include <array>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "ferro/app/json_report.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/field_file.hpp"
#include "ferro/model/field_residuals.hpp"

namespace ferro::app {
namespace {

constexpr double kToMm = 1e3;
constexpr double kToMt = 1e3;

/// Residuals of all coils (index 0) and of each coil (1..5).
using ResidualTable = std::array<FieldResiduals, kNumCoils + 1>;

ResidualTable residualTable(const FieldMap& map, const std::vector<FieldSample>& samples) {
  ResidualTable table;
  table[0] = fieldResiduals(map, samples);
  for (int c = 0; c < kNumCoils; ++c) table[static_cast<size_t>(c + 1)] = fieldResiduals(map, samples, c);
  return table;
}

nlohmann::json numberOrNull(bool present, double value) { return present ? nlohmann::json(value) : nlohmann::json(); }

/// REPORT.json keys of one residual set under `prefix` (train / validate); all null when absent.
void addResiduals(nlohmann::json& out, const std::string& prefix, const FieldResiduals* r) {
  const bool b = r != nullptr && r->samples > 0;
  const bool g = r != nullptr && r->gradient_samples > 0;
  out[prefix + "_samples"] = r ? nlohmann::json(r->samples) : nlohmann::json();
  out[prefix + "_b_rms_mt"] = numberOrNull(b, b ? r->b_rms_t * kToMt : 0.0);
  out[prefix + "_b_max_mt"] = numberOrNull(b, b ? r->b_max_t * kToMt : 0.0);
  out[prefix + "_grad_rms_t_per_m"] = numberOrNull(g, g ? r->gradient_rms_t_per_m : 0.0);
  out[prefix + "_grad_max_t_per_m"] = numberOrNull(g, g ? r->gradient_max_t_per_m : 0.0);
}

void printRow(std::ostream& out, const char* set, const std::string& coil, const FieldResiduals& r) {
  fmt::print(out, "{:<9} {:<5} {:>7} {:>9.4f} {:>9.4f}", set, coil, r.samples, r.b_rms_t * kToMt, r.b_max_t * kToMt);
  if (r.gradient_samples > 0) {
    fmt::print(out, " {:>11.5f} {:>11.5f}\n", r.gradient_rms_t_per_m, r.gradient_max_t_per_m);
  } else {
    fmt::print(out, " {:>11} {:>11}\n", "-", "-");
  }
}

void printTable(std::ostream& out, const char* set, const ResidualTable& table) {
  for (int c = 1; c <= kNumCoils; ++c) printRow(out, set, fmt::to_string(c), table[static_cast<size_t>(c)]);
  printRow(out, set, "all", table[0]);
}

std::vector<FieldSample> readChecked(const std::string& file, const CalibrateOptions& options, bool training) {
  std::vector<FieldSample> samples = readMeasurements(file, options.csv);
  if (!training) return samples;
  std::array<int, kNumCoils> rows{};
  for (const FieldSample& s : samples) ++rows[static_cast<size_t>(s.coil)];
  for (int c = 0; c < kNumCoils; ++c) {
    if (rows[static_cast<size_t>(c)] < options.fit.min_samples_per_coil) {
      throw ConfigError(file, "",
                        fmt::format("coil {} has {} rows; the fit needs at least {} per coil (e.g. a 4 x 4 grid)",
                                    c + 1, rows[static_cast<size_t>(c)], options.fit.min_samples_per_coil));
    }
  }
  return samples;
}

}  // namespace

nlohmann::json calibrate(const CalibrateOptions& options, std::ostream& table) {
  requireOutputsApartFromInputs({{"--out", options.out}, {"--report", options.report}},
                                {{"measurement file", options.measurements}, {"--validate file", options.validate}});
  const std::vector<FieldSample> training = readChecked(options.measurements, options, true);
  std::optional<std::vector<FieldSample>> validation;
  if (!options.validate.empty()) validation = readChecked(options.validate, options, false);

  std::optional<CalibratedFieldMap> map;
  try {
    map.emplace(fitFieldMap(training, options.fit));
  } catch (const InputError& e) {
    throw ConfigError(options.measurements, "", std::string("cannot fit these measurements: ") + e.what());
  }

  const ResidualTable train = residualTable(*map, training);
  std::optional<ResidualTable> held_out;
  if (validation) held_out = residualTable(*map, *validation);

  nlohmann::json report;
  addResiduals(report, "train", &train[0]);
  addResiduals(report, "validate", held_out ? &(*held_out)[0] : nullptr);
  report["validate_outside"] = held_out ? nlohmann::json((*held_out)[0].outside) : nlohmann::json();
  nlohmann::json per_coil = nlohmann::json::array();
  for (int c = 1; c <= kNumCoils; ++c) {
    nlohmann::json row{{"coil", c}};
    addResiduals(row, "train", &train[static_cast<size_t>(c)]);
    addResiduals(row, "validate", held_out ? &(*held_out)[static_cast<size_t>(c)] : nullptr);
    per_coil.push_back(row);
  }
  report["per_coil"] = per_coil;
  const SplineGrid& grid = map->grid();
  report["fit"] = {{"knot_spacing_mm", grid.spacing_m * kToMm},
                   {"intervals", {grid.intervals_x, grid.intervals_y}},
                   {"smoothness", options.fit.smoothness},
                   {"curl_weight", options.fit.curl_weight},
                   {"region_area_mm2", map->region().area() * kToMm * kToMm}};

  const std::string fitted = fmt::format(
      "train B rms {:.4g} mT, max {:.4g} mT over {} rows; knot spacing {:.4g} mm, smoothness {:.4g}, curl weight {:.4g}.",
      train[0].b_rms_t * kToMt, train[0].b_max_t * kToMt, train[0].samples, grid.spacing_m * kToMm,
      options.fit.smoothness, options.fit.curl_weight);
  saveFieldFile(options.out, *map, {"Fitted by `ferro calibrate` from " + options.measurements + ":", fitted});
  if (!options.report.empty()) {
    writeJsonReport(options.report, report);
  }

  table << "field residuals: |B_map I - B| [mT], |grad B_map I - grad B| (Frobenius) [T/m]\n";
  table << "set       coil     rows  B rms mT  B max mT  grad rms T/m grad max T/m\n";
  printTable(table, "train", train);
  if (held_out) {
    printTable(table, "validate", *held_out);
    if ((*held_out)[0].outside > 0) {
      fmt::print(table, "{} validation rows lie outside the calibrated region and are not scored\n",
                 (*held_out)[0].outside);
    }
  }
  fmt::print(table, "wrote {}{}\n", options.out, options.report.empty() ? "" : " and " + options.report);
  return report;
}

}  // namespace ferro::app
