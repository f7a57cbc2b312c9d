#include "ferro/app/identify.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ferro/app/motion_log.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/controller_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/rig_file.hpp"

namespace ferro::app {
namespace {

constexpr double kMm = 1e-3;
constexpr double kMu0 = 4e-7 * M_PI;

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g %%", 100.0 * fraction);
  return text;
}

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

}  // namespace

nlohmann::json identify(const IdentifyOptions& options, std::ostream& out) {
  const Rig rig = loadRig(options.rig);
  std::vector<MotionSample> kept;
  for (const MotionSample& s : readMotionLog(options.log)) {
    if (s.t_s >= options.from_s) kept.push_back(s);
  }
  const std::unique_ptr<FieldMap> map = makeControllerFieldMap(rig);
  const double mass = rig.droplet.massKg();
  const MotionFit fit = fitDropletMotion(kept, *map, mass, options.fit);

  const bool separated = fit.time_constant_rel_error <= options.max_time_constant_error;
  const double drag = separated ? fit.drag_n_s_per_m : rig.droplet.drag_n_s_per_m;
  const double force = fit.mobility * drag;
  const double fraction = force * kMu0 / rig.droplet.volume_m3;
  if (!(fraction < 1.0)) {
    throw std::runtime_error("the fitted force coefficient k = " + scientific(force) +
                             " is beyond what any susceptibility of a " + scientific(rig.droplet.volume_m3 * 1e6) +
                             " ml droplet gives (k < V / mu0 = " + scientific(rig.droplet.volume_m3 / kMu0) +
                             "): the rig's field map is likely too weak (coils.centre_field_mt) or the volume wrong");
  }
  const double susceptibility = fraction / (1.0 - fraction);

  char line[256];
  std::string wandering = options.fit.difference_equations ? "differenced away" : "not modelled";
  if (fit.windows > 0) wandering += ", held constant over " + std::to_string(fit.windows) + " windows";
  std::snprintf(line, sizeof line, "%s on rig '%s' (droplet mass %s kg): %d equations from %zu cycles; the wandering force %s\n",
                options.log.c_str(), rig.name.c_str(), scientific(mass).c_str(), fit.equations, kept.size(),
                wandering.c_str());
  out << line;
  std::snprintf(line, sizeof line, "  time constant m/k_d   %10.3f ms        ± %s\n", fit.time_constant_s * 1e3,
                percent(fit.time_constant_rel_error).c_str());
  out << line;
  std::snprintf(line, sizeof line, "  mobility k/k_d        %10.4g m/s/(T²/m) ± %s   (correlation of their errors %.2f)\n",
                fit.mobility, percent(fit.mobility_rel_error).c_str(), fit.correlation);
  out << line;
  std::snprintf(line, sizeof line, "  drag k_d              %10.4g N s/m     ± %s   (rig: %s)\n", fit.drag_n_s_per_m,
                percent(fit.drag_rel_error).c_str(), scientific(rig.droplet.drag_n_s_per_m).c_str());
  out << line;
  std::snprintf(line, sizeof line, "  force coefficient k   %10.4g           ± %s   (rig: %s)\n", fit.force_coefficient,
                percent(fit.force_rel_error).c_str(), scientific(rig.droplet.forceCoefficient()).c_str());
  out << line;
  if (fit.drag_anisotropy_fitted) {
    std::snprintf(line, sizeof line, "  drag anisotropy e     %10.3f           ± %.2g   (k_d σ^-e along the long axis, k_d σ^e across)\n",
                  fit.drag_anisotropy_exponent, fit.drag_anisotropy_error);
  } else {
    std::snprintf(line, sizeof line, "  drag anisotropy e     %10.3f           (held: %s)\n", fit.drag_anisotropy_exponent,
                  options.fit.fit_drag_anisotropy ? "the log's shapes do not vary" : "as given");
  }
  out << line;
  if (options.fit.per_coil_gains) {
    out << "  coil gains (geometric mean 1):";
    for (int i = 0; i < kNumCoils; ++i) {
      std::snprintf(line, sizeof line, fit.gain_fitted[i] ? "  %d: %.4f ± %s" : "  %d: not driven", i + 1, fit.gains[i],
                    percent(fit.gain_rel_errors[i]).c_str());
      out << line;
    }
    out << "\n  (reported only: the rig file has no per-coil gains; `ferro calibrate` measures each coil's field)\n";
  }
  std::snprintf(line, sizeof line, "  residual %.3g mm per cycle, %s of the %.3g mm the equations explain\n",
                fit.residual_rms_m / kMm, percent(fit.residual_rms_m / fit.explained_rms_m).c_str(),
                fit.explained_rms_m / kMm);
  out << line;
  if (!separated) {
    out << "  the log's transients do not pin down the time constant (± " << percent(fit.time_constant_rel_error)
        << ", more than " << percent(options.max_time_constant_error)
        << "): only k/k_d is identified; the rig's k_d is kept and k follows from k/k_d. A log of coil steps "
           "with the droplet in view separates the two.\n";
  }

  nlohmann::json report = {
      {"log", options.log},
      {"rig", options.rig},
      {"equations", fit.equations},
      {"windows", fit.windows},
      {"time_constant_ms", fit.time_constant_s * 1e3},
      {"time_constant_rel_error", fit.time_constant_rel_error},
      {"mobility", fit.mobility},
      {"mobility_rel_error", fit.mobility_rel_error},
      {"correlation", fit.correlation},
      {"drag_anisotropy_exponent", fit.drag_anisotropy_exponent},
      {"drag_anisotropy_fitted", fit.drag_anisotropy_fitted},
      {"drag_n_s_per_m", fit.drag_n_s_per_m},
      {"drag_rel_error", fit.drag_rel_error},
      {"force_coefficient", fit.force_coefficient},
      {"force_rel_error", fit.force_rel_error},
      {"residual_rms_mm", fit.residual_rms_m / kMm},
      {"explained_rms_mm", fit.explained_rms_m / kMm},
      {"time_constant_identified", separated},
      {"written_drag_n_s_per_m", drag},
      {"written_susceptibility", susceptibility},
  };
  if (options.fit.per_coil_gains) {
    nlohmann::json gains = nlohmann::json::array(), errors = nlohmann::json::array();
    for (int i = 0; i < kNumCoils; ++i) {
      gains.push_back(fit.gain_fitted[i] ? nlohmann::json(fit.gains[i]) : nlohmann::json());
      errors.push_back(fit.gain_fitted[i] ? nlohmann::json(fit.gain_rel_errors[i]) : nlohmann::json());
    }
    report["gains"] = gains;
    report["gain_rel_errors"] = errors;
  }

  if (!options.out.empty()) {
    Rig identified = rig;
    identified.droplet.drag_n_s_per_m = drag;
    identified.droplet.susceptibility = susceptibility;
    char k_text[160];
    std::snprintf(k_text, sizeof k_text, "k_d %s N s/m (± %s), k %s (± %s) as susceptibility %s",
                  scientific(drag).c_str(), percent(separated ? fit.drag_rel_error : 0.0).c_str(),
                  scientific(force).c_str(), percent(separated ? fit.force_rel_error : fit.mobility_rel_error).c_str(),
                  scientific(susceptibility).c_str());
    saveRigFile(options.out, identified,
                {"Identified by `ferro identify` from " + options.log + " on rig " + options.rig + ":", k_text,
                 separated ? "both from the log" : "k_d kept from the rig: the log did not pin down the time constant"});
    out << "wrote " << options.out << " (droplet.drag_n_s_per_m " << scientific(drag) << ", droplet.susceptibility "
        << scientific(susceptibility) << ")\n";
  }
  if (!options.report.empty()) {
    std::ofstream file(options.report);
    file << report.dump(2) << "\n";
    if (!file) throw ConfigError(options.report, "", "cannot write the report");
    out << "wrote " << options.report << "\n";
  }
  return report;
}

}  // namespace ferro::app
