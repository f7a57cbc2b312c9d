#pragma once
// The simulated rig's observations without images: the plant's state, its positions with
// seeded Gaussian noise of the scenario's camera noise, shape and axis exact.

#include <cstdint>
#include <random>

#include "ferro/hardware/observation_source.hpp"
#include "ferro/model/plant.hpp"

namespace ferro::sim {

class NoisyStateSource final : public hardware::ObservationSource {
 public:
  /// `state` (the plant's) must outlive this; it is read at each track().
  NoisyStateSource(const PlantState& state, double noise_m, std::uint64_t seed);

  bool grab(double) override { return true; }
  const estimation::Observation& track() override;
  const hardware::Frame* frame() const override { return nullptr; }
  std::int64_t droppedFrames() const override { return 0; }

 private:
  const PlantState& state_;
  std::normal_distribution<double> noise_;
  std::mt19937_64 rng_;
  estimation::Observation observation_;
};

}  // namespace ferro::sim
