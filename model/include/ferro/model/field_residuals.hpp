#pragma once
// How well a field map reproduces measurements: field and gradient residuals, RMS and max.
// The field error of a sample is the Euclidean norm of (B_map(p) I − B_measured), the gradient
// error the Frobenius norm of the 2 × 2 gradient difference. Samples where the map does not
// hold (contains() is false) are counted but not scored: there it is not meant to be right.

#include <optional>
#include <vector>

#include "ferro/model/field_map.hpp"
#include "ferro/model/field_sample.hpp"

namespace ferro {

struct FieldResiduals {
  /// Samples scored (inside the map's region) and left out (outside it).
  int samples = 0;
  int outside = 0;
  double b_rms_t = 0.0;
  double b_max_t = 0.0;
  /// Scored samples that carry a measured gradient; the gradient statistics are over these.
  int gradient_samples = 0;
  double gradient_rms_t_per_m = 0.0;
  double gradient_max_t_per_m = 0.0;
};

/// Residuals over all samples, or only those of one 0-based coil.
FieldResiduals fieldResiduals(const FieldMap& map, const std::vector<FieldSample>& samples,
                              std::optional<int> coil = std::nullopt);

}  // namespace ferro
