#pragma once
// A field map with coils taken out, and with each coil's identified gain: what the controllers
// and the estimator plan on once the rig loop has found a coil dead (the driver measures no
// current where one was commanded), or the estimator has learnt a coil stronger or weaker than
// its calibration (estimation::CoilGainIdentifier). A dead coil's columns of the field matrix and
// of all its derivatives are zero, so the models know that its current moves nothing, and the
// controllers stop spending power on it; a gained coil's are scaled.

#include "ferro/model/field_map.hpp"

namespace ferro {

class MaskedFieldMap final : public FieldMap {
 public:
  /// All coils in use. The base map must outlive this one.
  explicit MaskedFieldMap(const FieldMap& base) : base_(base) {}

  /// Takes coil `coil` (0-based) out of the model. Throws std::out_of_range for an index that is
  /// not a coil's.
  void disableCoil(int coil);
  /// 1 for a coil in use, 0 for one taken out.
  const Currents& inUse() const { return in_use_; }
  /// Each coil's field as a multiple of the base map's (a coil taken out stays out).
  void setCoilGains(const Currents& gains);

  void evaluate(const Vec2& p, int order, FieldJet& jet) const override;
  bool contains(const Vec2& p) const override { return base_.contains(p); }

 private:
  const FieldMap& base_;
  Currents in_use_ = Currents::Ones();
  Currents gains_ = Currents::Ones();
  /// in_use_ times gains_: what each column is multiplied by.
  Currents scale_ = Currents::Ones();
};

}  // namespace ferro
