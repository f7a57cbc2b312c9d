#include "ferro/app/identify.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "ferro/app/json_report.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/app/motion_log.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/controller_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/rig_file.hpp"

namespace ferro::app {
namespace {

constexpr double kMm = 1e-3;
constexpr double kMu0 = 4e-7 * M_PI;

std::string percent(double fraction) { return fmt::format("{:.2g} %", 100.0 * fraction); }

std::string scientific(double value) { return fmt::format("{:.4g}", value); }

}  // namespace

nlohmann::json identify(const IdentifyOptions& options, std::ostream& out) {
  requireOutputsApartFromInputs({{"--out", options.out}, {"--report", options.report}}, {{"log", options.log}});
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

  std::string wandering = options.fit.difference_equations ? "differenced away" : "not modelled";
  if (fit.windows > 0) wandering += fmt::format(", held constant over {} windows", fit.windows);
  fmt::print(out, "{} on rig '{}' (droplet mass {} kg): {} equations from {} cycles; the wandering force {}\n",
             options.log, rig.name, scientific(mass), fit.equations, kept.size(), wandering);
  fmt::print(out, "  time constant m/k_d   {:>10.3f} ms        ± {}\n", fit.time_constant_s * 1e3,
             percent(fit.time_constant_rel_error));
  fmt::print(out, "  mobility k/k_d        {:>10.4g} m/s/(T²/m) ± {}   (correlation of their errors {:.2f})\n",
             fit.mobility, percent(fit.mobility_rel_error), fit.correlation);
  fmt::print(out, "  drag k_d              {:>10.4g} N s/m     ± {}   (rig: {})\n", fit.drag_n_s_per_m,
             percent(fit.drag_rel_error), scientific(rig.droplet.drag_n_s_per_m));
  fmt::print(out, "  force coefficient k   {:>10.4g}           ± {}   (rig: {})\n", fit.force_coefficient,
             percent(fit.force_rel_error), scientific(rig.droplet.forceCoefficient()));
  if (fit.drag_anisotropy_fitted) {
    fmt::print(
        out, "  drag anisotropy e     {:>10.3f}           ± {:.2g}   (k_d σ^-e along the long axis, k_d σ^e across)\n",
        fit.drag_anisotropy_exponent, fit.drag_anisotropy_error);
  } else {
    fmt::print(out, "  drag anisotropy e     {:>10.3f}           (held: {})\n", fit.drag_anisotropy_exponent,
               options.fit.fit_drag_anisotropy ? "the log's shapes do not vary" : "as given");
  }
  if (options.fit.per_coil_gains) {
    out << "  coil gains (geometric mean 1):";
    for (int i = 0; i < kNumCoils; ++i) {
      if (fit.gain_fitted[i]) {
        fmt::print(out, "  {}: {:.4f} ± {}", i + 1, fit.gains[i], percent(fit.gain_rel_errors[i]));
      } else {
        fmt::print(out, "  {}: not driven", i + 1);
      }
    }
    out << "\n  (reported only: the rig file has no per-coil gains; `ferro calibrate` measures each coil's field)\n";
  }
  fmt::print(out, "  residual {:.3g} mm per cycle, {} of the {:.3g} mm the equations explain\n",
             fit.residual_rms_m / kMm, percent(fit.residual_rms_m / fit.explained_rms_m), fit.explained_rms_m / kMm);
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
    const std::string k_text =
        fmt::format("k_d {} N s/m (± {}), k {} (± {}) as susceptibility {}", scientific(drag),
                    percent(separated ? fit.drag_rel_error : 0.0), scientific(force),
                    percent(separated ? fit.force_rel_error : fit.mobility_rel_error), scientific(susceptibility));
    saveRigFile(
        options.out, identified,
        {"Identified by `ferro identify` from " + options.log + " on rig " + options.rig + ":", k_text,
         separated ? "both from the log" : "k_d kept from the rig: the log did not pin down the time constant"});
    out << "wrote " << options.out << " (droplet.drag_n_s_per_m " << scientific(drag) << ", droplet.susceptibility "
        << scientific(susceptibility) << ")\n";
  }
  if (!options.report.empty()) {
    writeJsonReport(options.report, report);
    out << "wrote " << options.report << "\n";
  }
  return report;
}

}  // namespace ferro::app
