#include "ferro/model/monopole_field_map.hpp"

#include <cmath>

namespace ferro {

MonopoleFieldMap::MonopoleFieldMap(const std::array<Vec2, kNumCoils>& sources,
                                   const std::array<double, kNumCoils>& strength, double valid_radius_m)
    : sources_(sources), strength_(strength), valid_radius_m_(valid_radius_m) {}

MonopoleFieldMap MonopoleFieldMap::fromRig(const Rig& rig) {
  std::array<Vec2, kNumCoils> sources;
  std::array<double, kNumCoils> strength;
  const double r0 = rig.coils.source_distance_m;
  // |B| = c I / r0² at the centre for one coil at the current limit.
  const double c = rig.coils.centre_field_t * r0 * r0 / rig.coils.max_current_a;
  for (size_t i = 0; i < static_cast<size_t>(kNumCoils); ++i) {
    sources[i] = r0 * Vec2(std::cos(rig.coils.angle_rad[i]), std::sin(rig.coils.angle_rad[i]));
    strength[i] = c;
  }
  return MonopoleFieldMap(sources, strength, rig.dish_diameter_m / 2.0);
}

MonopoleFieldMap MonopoleFieldMap::withGains(const Currents& gain) const {
  std::array<double, kNumCoils> strength = strength_;
  for (size_t i = 0; i < static_cast<size_t>(kNumCoils); ++i) strength[i] *= gain(static_cast<int>(i));
  return MonopoleFieldMap(sources_, strength, valid_radius_m_);
}

MonopoleFieldMap MonopoleFieldMap::rewired(const std::array<int, kNumCoils>& coil_of_channel,
                                           const Currents& sign) const {
  std::array<Vec2, kNumCoils> sources;
  std::array<double, kNumCoils> strength;
  for (size_t c = 0; c < static_cast<size_t>(kNumCoils); ++c) {
    const size_t coil = static_cast<size_t>(coil_of_channel[c]);
    sources[c] = sources_[coil];
    strength[c] = strength_[coil] * sign(static_cast<int>(c));
  }
  return MonopoleFieldMap(sources, strength, valid_radius_m_);
}

bool MonopoleFieldMap::contains(const Vec2& p) const { return p.norm() <= valid_radius_m_; }

void MonopoleFieldMap::evaluate(const Vec2& p, int order, FieldJet& jet) const {
  // Derivatives of c d_a / r³ with d = p - s, written with Kronecker deltas; each order adds a
  // factor -n d u^(n+2) from differentiating u^n = r^-n.
  for (int i = 0; i < kNumCoils; ++i) {
    const Vec2 d = p - sources_[static_cast<size_t>(i)];
    const double c = strength_[static_cast<size_t>(i)];
    const double u2 = 1.0 / d.squaredNorm();
    const double u = std::sqrt(u2);
    const double u3 = u * u2, u5 = u3 * u2, u7 = u5 * u2, u9 = u7 * u2;
    auto delta = [](int a, int b) { return a == b ? 1.0 : 0.0; };
    for (int a = 0; a < 2; ++a) {
      jet.b(a, i) = c * d(a) * u3;
      if (order < 1) continue;
      for (int b = 0; b < 2; ++b) {
        jet.d1[static_cast<size_t>(b)](a, i) = c * (delta(a, b) * u3 - 3.0 * d(a) * d(b) * u5);
      }
      if (order < 2) continue;
      for (int b = 0; b < 2; ++b) {
        for (int e = b; e < 2; ++e) {
          const double v = -3.0 * (delta(a, b) * d(e) + delta(a, e) * d(b) + delta(b, e) * d(a)) * u5 +
                           15.0 * d(a) * d(b) * d(e) * u7;
          jet.d2[static_cast<size_t>(b + e)](a, i) = c * v;
        }
      }
      if (order < 3) continue;
      // Index (b, e, f) with b <= e <= f covers xxx, xxy, xyy, yyy.
      for (int b = 0; b < 2; ++b) {
        for (int e = b; e < 2; ++e) {
          for (int f = e; f < 2; ++f) {
            const double dd = delta(a, b) * delta(e, f) + delta(a, e) * delta(b, f) + delta(a, f) * delta(b, e);
            const double dpp = delta(a, b) * d(e) * d(f) + delta(a, e) * d(b) * d(f) + delta(a, f) * d(b) * d(e) +
                               delta(b, e) * d(a) * d(f) + delta(b, f) * d(a) * d(e) + delta(e, f) * d(a) * d(b);
            const double v = -3.0 * dd * u5 + 15.0 * dpp * u7 - 105.0 * d(a) * d(b) * d(e) * d(f) * u9;
            jet.d3[static_cast<size_t>(b + e + f)](a, i) = c * v;
          }
        }
      }
    }
  }
}

}  // namespace ferro
