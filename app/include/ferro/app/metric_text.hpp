#pragma once
// A summary's or a bench's metric as the printed lines show it: fixed decimals and its unit,
// or "n/a" where the JSON holds null (nothing was measured).

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace ferro::app {

/// `value` with `digits` decimals followed by `unit` (e.g. " ms"), or "n/a" when it is not a
/// number.
std::string metricText(const nlohmann::json& value, int digits, std::string_view unit = "");

}  // namespace ferro::app
