#include "ferro/app/csv.hpp"

#include <cmath>
#include <cstdlib>

namespace ferro::app {

std::vector<std::string> splitCsvLine(std::string_view line) {
  std::vector<std::string> fields;
  if (line.empty()) return fields;
  std::size_t start = 0;
  for (std::size_t comma = line.find(','); comma != std::string_view::npos; comma = line.find(',', start)) {
    fields.emplace_back(line.substr(start, comma - start));
    start = comma + 1;
  }
  fields.emplace_back(line.substr(start));
  return fields;
}

std::string trimmedCsvField(std::string_view text) {
  const auto begin = text.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  return std::string(text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1));
}

std::vector<std::string> splitTrimmedCsvLine(std::string_view line) {
  std::vector<std::string> fields = splitCsvLine(line);
  for (std::string& field : fields) field = trimmedCsvField(field);
  return fields;
}

std::optional<double> csvNumber(const std::string& field) {
  const char* begin = field.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (field.empty() || end != begin + field.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string csvQuoted(std::string_view text) {
  if (text.find_first_of(",\"\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c == '\n' ? ' ' : c;
  }
  return quoted + "\"";
}

}  // namespace ferro::app
