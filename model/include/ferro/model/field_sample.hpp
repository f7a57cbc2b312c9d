#pragma once
// One field measurement: a probe at a position, one coil driven with a known current.

#include <optional>

#include "ferro/model/types.hpp"

namespace ferro {

struct FieldSample {
  Vec2 position = Vec2::Zero();
  /// 0-based coil index (1-based in files).
  int coil = 0;
  double current_a = 0.0;
  /// Measured planar field [T].
  Vec2 field_t = Vec2::Zero();
  /// Measured gradient, (r, c) = dB_r / dp_c [T/m], when the probe gives one.
  std::optional<Mat2> gradient_t_per_m;
};

}  // namespace ferro
