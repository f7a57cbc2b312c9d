#include "ferro/app/budget_fit.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "ferro/app/run_metrics.hpp"

namespace ferro::app {
namespace {

using nlohmann::json;

constexpr double kUsPerMs = 1e3;

json spread(const std::vector<double>& v) {
  const double max = v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
  return {{"p50", orNull(percentile(v, 0.5))}, {"p99", orNull(percentile(v, 0.99))}, {"max", orNull(max)}};
}

}  // namespace

json compareBudget(const std::vector<SolveSample>& solves, double budget_ms) {
  std::vector<const SolveSample*> used;
  for (const SolveSample& s : solves) {
    if (s.virtual_ms > 0.0 && std::isfinite(s.wall_ms)) used.push_back(&s);
  }
  json out = {{"solves", used.size()}, {"budget_ms", budget_ms}};
  // Four unknowns: fewer solves than that leave the fit undetermined.
  constexpr std::size_t kFitUnknowns = 4;
  if (used.size() < kFitUnknowns) {
    out["fit_us"] = nullptr;
    out["iteration_ms"] = out["slowdown"] = out["longest_permitted_solve_ms"] = nullptr;
    return out;
  }
  Eigen::MatrixXd a(static_cast<Eigen::Index>(used.size()), static_cast<Eigen::Index>(kFitUnknowns));
  Eigen::VectorXd b(static_cast<Eigen::Index>(used.size()));
  std::vector<double> slowdown;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const SolveSample& s = *used[i];
    const auto r = static_cast<Eigen::Index>(i);
    a.row(r) << 1.0, s.iterations, s.trial_points - s.iterations, s.regularized;
    b(r) = s.wall_ms;
    slowdown.push_back(s.wall_ms / s.virtual_ms);
  }
  const Eigen::Vector4d c = a.colPivHouseholderQr().solve(b);
  out["fit_us"] = {{"setup_us", c(0) * kUsPerMs},
                   {"iteration_us", c(1) * kUsPerMs},
                   {"extra_trial_us", c(2) * kUsPerMs},
                   {"regularization_us", c(3) * kUsPerMs}};
  std::vector<double> per_iteration;
  for (const SolveSample* s : used) {
    if (s->iterations > 0) per_iteration.push_back((s->wall_ms - c(0)) / s->iterations);
  }
  out["iteration_ms"] = spread(per_iteration);
  const json ratio = spread(slowdown);
  out["slowdown"] = ratio;
  out["longest_permitted_solve_ms"] = {{"p99", orNull(budget_ms * ratio["p99"].get<double>())},
                                       {"max", orNull(budget_ms * ratio["max"].get<double>())}};
  return out;
}

}  // namespace ferro::app
