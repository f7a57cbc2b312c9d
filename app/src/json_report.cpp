#include "ferro/app/json_report.hpp"

#include <fstream>

#include "ferro/model/config_error.hpp"

namespace ferro::app {

void writeJsonReport(const std::string& file, const nlohmann::json& report) {
  std::ofstream out(file);
  out << report.dump(2) << "\n";
  out.flush();
  if (!out) throw ConfigError(file, "", "cannot write the report");
}

}  // namespace ferro::app
