#include "ferro/app/summary_text.hpp"

#include <fmt/format.h>

#include "ferro/app/metric_text.hpp"

namespace ferro::app {
namespace {

/// Five characters of the angle, as `ferro sim` has always printed it.
std::string angle(const nlohmann::json& value) {
  return value.is_number() ? fmt::format("{:.6f}", value.get<double>()).substr(0, 5) + " deg" : "n/a";
}

/// "; coil 1 found dead at 3.22 s" for each dead coil the summary lists.
std::string deadCoils(const nlohmann::json& s) {
  std::string text;
  if (!s.contains("dead_coils")) return text;
  for (const auto& coil : s["dead_coils"]) {
    text += fmt::format("; coil {} found dead at {}", coil["coil"].get<int>(), metricText(coil["found_at_s"], 2, " s"));
  }
  return text;
}

/// " (outside its tolerance for 1.84 s)" when the axis or σ was, else nothing.
std::string outsideTolerance(const nlohmann::json& s) {
  const nlohmann::json& seconds = s.value("tolerance_violation_s", nlohmann::json());
  if (!seconds.is_number() || seconds.get<double>() <= 0.0) return "";
  return " (outside its tolerance for " + metricText(seconds, 2, " s") + ")";
}

}  // namespace

std::string describeSummary(const nlohmann::json& s) {
  const std::string head = s["scenario"].get<std::string>() + " with " + s["controller"].get<std::string>() + ": ";
  const std::string tail = fmt::format("; max |I| {}; mean power {}{}", metricText(s["max_abs_current_a"], 2, " A"),
                                       metricText(s["mean_power_w"], 1, " W"), deadCoils(s));
  if (s["completed"].is_boolean()) {
    const std::string outcome = s["completed"].get<bool>()
                                    ? "completed in " + metricText(s["time_to_complete_s"], 1, " s")
                                    : "not completed (progress " + metricText(s["ball_progress"], 3) + ")";
    return fmt::format("{}ball error rms {}, max {}; {}{}", head, metricText(s["ball_error_mm"]["rms"], 3, " mm"),
                       metricText(s["ball_error_mm"]["max"], 3, " mm"), outcome, tail);
  }
  return fmt::format("{}droplet error rms {}, max {}; angle error rms {}{}{}", head,
                     metricText(s["droplet_error_mm"]["rms"], 3, " mm"),
                     metricText(s["droplet_error_mm"]["max"], 3, " mm"), angle(s["angle_error_deg"]["rms"]),
                     outsideTolerance(s), tail);
}

}  // namespace ferro::app
