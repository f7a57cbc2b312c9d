#include "ferro/model/masked_field_map.hpp"

#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace ferro {

void MaskedFieldMap::disableCoil(int coil) {
  if (coil < 0 || coil >= kNumCoils) {
    throw std::out_of_range(fmt::format("MaskedFieldMap: no coil {} (0-based, {} coils)", coil, kNumCoils));
  }
  in_use_[coil] = 0.0;
  scale_ = in_use_.cwiseProduct(gains_);
}

void MaskedFieldMap::setCoilGains(const Currents& gains) {
  gains_ = gains;
  scale_ = in_use_.cwiseProduct(gains_);
}

void MaskedFieldMap::evaluate(const Vec2& p, int order, FieldJet& jet) const {
  base_.evaluate(p, order, jet);
  if ((scale_.array() == 1.0).all()) return;
  const auto mask = scale_.transpose().replicate<2, 1>().array();
  jet.b.array() *= mask;
  if (order >= 1) {
    for (FieldMatrix& d : jet.d1) d.array() *= mask;
  }
  if (order >= 2) {
    for (FieldMatrix& d : jet.d2) d.array() *= mask;
  }
  if (order >= 3) {
    for (FieldMatrix& d : jet.d3) d.array() *= mask;
  }
}

}  // namespace ferro
