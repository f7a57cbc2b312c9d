#pragma once
// Currents that change every 0.4 s to a random pattern of at most `peak`: the droplet wanders,
// turning, speeding up and slowing down. Beyond 8 mm from the centre the pattern is the one of a
// few random draws that pulls it back most, so it never reaches the rim (whose push the
// estimator does not model).

#include <random>

#include "ferro/model/actuation.hpp"
#include "ferro/model/field_map.hpp"

namespace ferro::testing {

class WanderingCurrents {
 public:
  WanderingCurrents(const FieldMap& map, double force_coefficient, unsigned seed)
      : actuation_(map, force_coefficient), rng_(seed) {}

  const Currents& next(int cycle, const Vec2& position, double peak = 0.8) {
    constexpr int kCyclesPerPattern = 20;
    constexpr double kPullBackBeyondM = 8e-3;
    constexpr int kDrawsWhenFar = 16;
    if (cycle % kCyclesPerPattern != 0) return currents_;
    std::uniform_real_distribution<double> current(-peak, peak);
    double best = -1e300;
    for (int draw = 0; draw < (position.norm() > kPullBackBeyondM ? kDrawsWhenFar : 1); ++draw) {
      Currents candidate;
      for (int i = 0; i < kNumCoils; ++i) candidate[i] = current(rng_);
      actuation_.evaluate(position, candidate, 0, data_);
      const double inwards = -data_.force.dot(position);
      if (inwards > best) {
        best = inwards;
        currents_ = candidate;
      }
    }
    return currents_;
  }

 private:
  Actuation actuation_;
  ActuationData data_;
  std::mt19937_64 rng_;
  Currents currents_ = Currents::Zero();
};

}  // namespace ferro::testing
