#pragma once
// Fits a CalibratedFieldMap to field measurements (design §4). Per coil, the unit-current
// field b = (bx, by) is a quintic tensor-product B-spline over a rectangle covering the samples;
// the coefficients minimise
//
//   Σ_samples |I b(p) − B|²
//     + N Ī² / cells · ( smoothness · ∫ Σ_{i} C(3,i) (h³ ∂x^{3−i} ∂y^i b)²
//                      + curl_weight · ∫ (h (∂x by − ∂y bx))² ) / h²
//
// (N samples of the coil, Ī² their mean squared current, h the knot spacing, `cells` the number
// of knot cells): both penalties are the mean over knot cells of how much the field changes
// across one cell through them, weighed against the mean squared residual, so their weights do
// not depend on the number of samples, the currents or the rig's size. The third-derivative
// penalty leaves quadratic fields free and fills the corners of the rectangle that no sample
// reaches; the curl penalty states that the measured in-plane field of a static source is
// curl-free (∂x By = ∂y Bx), which couples the two components and steadies the gradient.
// The normal equations are sparse (each sample touches 6 × 6 basis functions of each component)
// and are solved with SuiteSparse CHOLMOD.

#include <vector>

#include "ferro/model/calibrated_field_map.hpp"
#include "ferro/model/field_sample.hpp"

namespace ferro {

struct FieldFitSettings {
  /// Distance between knots [m]: 10 mm resolves a coil's 1/r² fall-off within 45 mm of the
  /// centre to below a probe's noise, with ≈ 1.3 samples of a 5 mm grid per coefficient; 5 mm
  /// would interpolate the noise (docs/calibration.md has the sweep behind these defaults).
  double knot_spacing_m = 0.01;
  /// Weight of the third-derivative penalty (> 0; see above). Small, because the coils' fields
  /// do change by their own size over a few knot intervals: it fills the corners without data
  /// and damps noise between samples without biasing the fit; 1e-4 and up smooths the field.
  double smoothness = 1e-6;
  /// Weight of the curl penalty (>= 0; see above); 1 cuts the field and gradient error in the
  /// dish by ≈ 40 % against 0, and 100 starts to bias near the coils.
  double curl_weight = 1.0;
  /// Fewest samples per coil: below a 4 × 4 grid a "calibration" is mostly the penalty's guess.
  int min_samples_per_coil = 16;
};

/// Fits every coil. The valid region is the intersection of the coils' sample hulls. Throws
/// InputError for samples that cannot be fitted (a coil with too few samples, samples spanning
/// no area, coils' regions that do not overlap, more knot cells than bounds::kMaxFitCells),
/// std::invalid_argument for bad settings or a bad sample (non-finite values, zero current, a
/// coil outside 0..4: the measurement reader refuses those), std::runtime_error when the
/// sparse solve fails.
CalibratedFieldMap fitFieldMap(const std::vector<FieldSample>& samples, const FieldFitSettings& settings = {});

}  // namespace ferro
