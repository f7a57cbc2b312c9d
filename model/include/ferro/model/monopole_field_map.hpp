#pragma once
// Design §1: each coil as a 3-D point monopole b_i(p) = c_i (p - s_i) / |p - s_i|^3 in the plane
// of its source. With s_i 65 mm from the centre this reproduces the paper's 6.5 mT, 0.2 T/m at
// the centre and 150 mT at the core tip for one coil at 2.5 A.

#include <array>

#include "ferro/model/field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro {

class MonopoleFieldMap final : public FieldMap {
 public:
  /// `strength` is c_i [T m²/A] per coil.
  MonopoleFieldMap(const std::array<Vec2, kNumCoils>& sources, const std::array<double, kNumCoils>& strength,
                   double valid_radius_m);
  /// The rig's nominal map: sources and strengths from its coil settings.
  static MonopoleFieldMap fromRig(const Rig& rig);
  /// The same map with every coil's strength multiplied by gain[i] (calibration error).
  MonopoleFieldMap withGains(const Currents& gain) const;
  /// The map as the driver's channels see it when channel c drives coil coil_of_channel[c]
  /// (a permutation) with polarity sign[c] (+1, or -1 for a coil wired the other way round).
  MonopoleFieldMap rewired(const std::array<int, kNumCoils>& coil_of_channel, const Currents& sign) const;

  void evaluate(const Vec2& p, int order, FieldJet& jet) const override;
  bool contains(const Vec2& p) const override;

  const std::array<Vec2, kNumCoils>& sources() const { return sources_; }

 private:
  std::array<Vec2, kNumCoils> sources_;
  std::array<double, kNumCoils> strength_;
  double valid_radius_m_;
};

}  // namespace ferro
