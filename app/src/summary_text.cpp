#include "ferro/app/summary_text.hpp"

#include <cstdio>

namespace ferro::app {
namespace {

std::string number(const nlohmann::json& value, const char* pattern) {
  if (!value.is_number()) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, pattern, value.get<double>());
  return text;
}

/// Five characters of the angle, as `ferro sim` has always printed it.
std::string angle(const nlohmann::json& value) {
  return value.is_number() ? std::to_string(value.get<double>()).substr(0, 5) + " deg" : "n/a";
}

/// "; coil 1 found dead at 3.22 s" for each dead coil the summary lists.
std::string deadCoils(const nlohmann::json& s) {
  std::string text;
  if (!s.contains("dead_coils")) return text;
  for (const auto& coil : s["dead_coils"]) {
    text += "; coil " + std::to_string(coil["coil"].get<int>()) + " found dead at " +
            number(coil["found_at_s"], "%.2f s");
  }
  return text;
}

}  // namespace

std::string describeSummary(const nlohmann::json& s) {
  const std::string head = s["scenario"].get<std::string>() + " with " + s["controller"].get<std::string>() + ": ";
  const std::string tail = "; max |I| " + number(s["max_abs_current_a"], "%.2f A") + "; mean power " +
                           number(s["mean_power_w"], "%.1f W") + deadCoils(s);
  if (s["completed"].is_boolean()) {
    const std::string outcome = s["completed"].get<bool>()
                                    ? "completed in " + number(s["time_to_complete_s"], "%.1f s")
                                    : "not completed (progress " + number(s["ball_progress"], "%.3f") + ")";
    return head + "ball error rms " + number(s["ball_error_mm"]["rms"], "%.3f mm") + ", max " +
           number(s["ball_error_mm"]["max"], "%.3f mm") + "; " + outcome + tail;
  }
  return head + "droplet error rms " + number(s["droplet_error_mm"]["rms"], "%.3f mm") + ", max " +
         number(s["droplet_error_mm"]["max"], "%.3f mm") + "; angle error rms " + angle(s["angle_error_deg"]["rms"]) +
         tail;
}

}  // namespace ferro::app
