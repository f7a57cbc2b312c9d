#include "ferro/model/field_residuals.hpp"

#include <algorithm>
#include <cmath>

namespace ferro {

FieldResiduals fieldResiduals(const FieldMap& map, const std::vector<FieldSample>& samples, std::optional<int> coil) {
  FieldResiduals r;
  double b_sq = 0.0, g_sq = 0.0;
  FieldJet jet;
  for (const FieldSample& s : samples) {
    if (coil && s.coil != *coil) continue;
    if (!map.contains(s.position)) {
      ++r.outside;
      continue;
    }
    map.evaluate(s.position, 1, jet);
    const auto c = s.coil;
    const double b_err = (jet.b.col(c) * s.current_a - s.field_t).norm();
    ++r.samples;
    b_sq += b_err * b_err;
    r.b_max_t = std::max(r.b_max_t, b_err);
    if (s.gradient_t_per_m) {
      Mat2 gradient;
      gradient << jet.d1[0].col(c), jet.d1[1].col(c);
      const double g_err = (gradient * s.current_a - *s.gradient_t_per_m).norm();
      ++r.gradient_samples;
      g_sq += g_err * g_err;
      r.gradient_max_t_per_m = std::max(r.gradient_max_t_per_m, g_err);
    }
  }
  if (r.samples > 0) r.b_rms_t = std::sqrt(b_sq / r.samples);
  if (r.gradient_samples > 0) r.gradient_rms_t_per_m = std::sqrt(g_sq / r.gradient_samples);
  return r;
}

}  // namespace ferro
