#include "ferro/app/ipopt_options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>

#include <IpIpoptApplication.hpp>
#include <IpRegOptions.hpp>
#include <fmt/format.h>

#include "ferro/model/input_file.hpp"
#include "ferro/model/nearest_name.hpp"

namespace ferro::app {
namespace {

/// Options the NMPC sets from its own settings keys (some again before every solve): a
/// pass-through value would be overwritten, or would override the key, so each is refused
/// with the key to use. linear_solver also keeps out solvers this build lacks (ma57).
const std::map<std::string, std::string>& ownedOptions() {
  static const std::map<std::string, std::string> owned{
      {"linear_solver", "nmpc.linear_solver (ldl | mumps)"},
      {"print_level", "nmpc.ipopt_print_level"},
      {"tol", "nmpc.tolerance"},
      {"acceptable_tol", "nmpc.acceptable_tolerance"},
      {"max_iter", "nmpc.max_iterations and nmpc.max_iterations_cold"},
      {"mu_init", "nmpc.cold_mu_init, nmpc.resume_mu_init and nmpc.warm_mu_init"},
      {"mumps_mem_percent", "nmpc.mumps_mem_percent"},
      {"warm_start_init_point", "nothing: the NMPC warm-starts by itself"},
      {"warm_start_same_structure", "nothing: the NMPC sets it after the first solve"},
      {"warm_start_bound_push", "nmpc.warm_bound_push"},
      {"warm_start_bound_frac", "nmpc.warm_bound_frac"},
      {"warm_start_mult_bound_push", "nmpc.warm_mult_bound_push"},
      {"derivative_test", "nmpc.derivative_check"},
      {"hessian_approximation", "nothing: the NMPC's exact Hessian is part of its design"},
      {"sb", "nothing: the banner is always off"},
  };
  return owned;
}

bool readsAsInteger(const std::string& text, long& value) {
  char* end = nullptr;
  errno = 0;
  value = std::strtol(text.c_str(), &end, 10);
  return !text.empty() && *end == '\0' && errno == 0;
}

bool readsAsNumber(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(value);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> readIpoptOptions(YamlSection& section) {
  // A throwaway application: its constructor registers every option this Ipopt build knows.
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  const Ipopt::SmartPtr<Ipopt::RegisteredOptions> registered = app->RegOptions();
  std::vector<std::string> known;
  for (const auto& entry : registered->RegisteredOptionsList()) known.push_back(entry.first);

  std::vector<std::pair<std::string, std::string>> options;
  for (const std::string& name : section.keys()) {
    const std::string value = section.text(name);
    const auto owned = ownedOptions().find(name);
    if (owned != ownedOptions().end()) section.fail(name, "is set by the NMPC's settings; use " + owned->second);
    const Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = registered->GetOption(name);
    if (Ipopt::IsNull(option)) {
      const std::string meant = nearestName(name, known);
      section.fail(name,
                   "not an option of this Ipopt" + (meant.empty() ? std::string() : "; did you mean '" + meant + "'?"));
    }
    long integer = 0;
    double number = 0.0;
    switch (option->Type()) {
      case Ipopt::OT_Integer:
        if (!readsAsInteger(value, integer) || !option->IsValidIntegerSetting(static_cast<Ipopt::Index>(integer)) ||
            integer != static_cast<Ipopt::Index>(integer)) {
          section.fail(name, "expected a whole number within Ipopt's range for it, got " + quoteExcerpt(value));
        }
        options.emplace_back(name, fmt::to_string(integer));
        break;
      case Ipopt::OT_Number:
        if (!readsAsNumber(value, number) || !option->IsValidNumberSetting(number)) {
          section.fail(name, "expected a number within Ipopt's range for it, got " + quoteExcerpt(value));
        }
        {
          // "1" would be passed as an integer, which Ipopt refuses for a real option: the
          // text keeps a decimal point.
          std::string written = fmt::format("{:.17g}", number);
          if (written.find_first_of(".eE") == std::string::npos) written += ".0";
          options.emplace_back(name, written);
        }
        break;
      case Ipopt::OT_String: {
        std::string valid;
        for (const auto& entry : option->GetValidStrings()) valid += (valid.empty() ? "" : " | ") + entry.value_;
        if (!option->IsValidStringSetting(value) || readsAsNumber(value, number)) {
          section.fail(name, "expected one of " + valid + ", got " + quoteExcerpt(value));
        }
        options.emplace_back(name, value);
        break;
      }
      case Ipopt::OT_Unknown:
        section.fail(name, "is an option Ipopt registers without a type; it cannot be passed through");
    }
  }
  section.finish();
  return options;
}

}  // namespace ferro::app
