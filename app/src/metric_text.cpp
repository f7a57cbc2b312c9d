#include "ferro/app/metric_text.hpp"

#include <fmt/format.h>

namespace ferro::app {

std::string metricText(const nlohmann::json& value, int digits, std::string_view unit) {
  if (!value.is_number()) return "n/a";
  return fmt::format("{:.{}f}{}", value.get<double>(), digits, unit);
}

}  // namespace ferro::app
