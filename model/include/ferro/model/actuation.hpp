#pragma once
// Currents -> field, field gradient and force (paper (2)-(5), (10)) with exact derivatives.
// Force: F = k (B·∇)B, F_r = k sum_a B_a dB_r/dp_a = k I^T Q_r I, quadratic in the currents.

#include <array>

#include "ferro/model/field_map.hpp"

namespace ferro {

/// Workspace of one actuation evaluation. Which members are valid depends on the order asked.
struct ActuationData {
  FieldJet jet;
  // order >= 0
  Vec2 b = Vec2::Zero();
  /// jb(r, a) = dB_r / dp_a.
  Mat2 jb = Mat2::Zero();
  Vec2 force = Vec2::Zero();
  // order >= 1
  /// dB/dI is jet.b; dF/dI:
  Mat2x5 df_di = Mat2x5::Zero();
  /// df_dp(r, c) = dF_r / dp_c.
  Mat2 df_dp = Mat2::Zero();
  // order >= 2
  /// d2f_di2[r] = d²F_r / dI², symmetric.
  std::array<CurrentsMatrix, 2> d2f_di2{};
  /// d2f_dp_di[r](c, i) = d²F_r / (dp_c dI_i).
  std::array<Mat2x5, 2> d2f_dp_di{};
  /// d2f_dp2[r](c, e) = d²F_r / (dp_c dp_e).
  std::array<Mat2, 2> d2f_dp2{};
  /// d2b_dp2[r](c, e) = d²B_r / (dp_c dp_e).
  std::array<Mat2, 2> d2b_dp2{};
};

class Actuation {
 public:
  /// `force_coefficient` is k of eq. (5). The map must outlive this object.
  Actuation(const FieldMap& map, double force_coefficient);

  /// Evaluates at position p and currents I up to derivative order 0, 1 or 2.
  void evaluate(const Vec2& p, const Currents& currents, int order, ActuationData& data) const;
  /// Same, from a jet already evaluated to order + 1.
  void evaluateFromJet(const Currents& currents, int order, ActuationData& data) const;

  /// Paper eq. (10): G = [k B^T R; k B^T S; Bsx; Bsy], linear in I for a given field B.
  GMatrix gMatrix(const FieldJet& jet, const Vec2& field) const;

  const FieldMap& map() const { return map_; }
  double forceCoefficient() const { return k_; }
  /// For a droplet whose force coefficient is identified online (estimation::Estimator).
  void setForceCoefficient(double force_coefficient) { k_ = force_coefficient; }

 private:
  const FieldMap& map_;
  double k_;
};

}  // namespace ferro
