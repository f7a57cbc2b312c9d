#include "ferro/sim/noisy_state_source.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro::sim {

NoisyStateSource::NoisyStateSource(const PlantState& state, double noise_m, std::uint64_t seed)
    : state_(state), noise_(0.0, noise_m), rng_(seed) {}

const estimation::Observation& NoisyStateSource::track() {
  estimation::Observation& o = observation_;
  const PlantState& s = state_;
  const auto draw = [this] { return noise_(rng_); };
  o.t_s = s.t_s;
  o.lost = false;
  o.confidence = 1.0;
  o.droplet_position = s.droplet_position + drawVec2(draw);
  o.droplet_sigma = s.droplet_sigma;
  o.droplet_axis = s.droplet_axis;
  o.ball_found = s.has_ball;
  o.ball_position = s.ball_position + drawVec2(draw);
  // Object 0 is the ball, with the ball's noise; the others draw their own after it.
  o.object_count = s.object_count;
  for (int i = 0; i < s.object_count; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    o.objects[k].found = true;
    o.objects[k].position = i == 0 ? o.ball_position : Vec2(s.objects[k].position + drawVec2(draw));
  }
  return o;
}

}  // namespace ferro::sim
