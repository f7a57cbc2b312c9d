#pragma once
// What the rig loop sees each cycle: a frame grabbed and tracked, or (the simulated rig
// without images) the plant's state plus noise. The two calls are the loop's grab and track
// stages, timed separately.

#include <cstdint>

#include "ferro/estimation/observation.hpp"
#include "ferro/hardware/camera.hpp"

namespace ferro::hardware {

class ObservationSource {
 public:
  virtual ~ObservationSource() = default;
  /// Takes this cycle's picture; `now_s` is the loop's clock. False when the source has ended.
  virtual bool grab(double now_s) = 0;
  /// Measures what grab() took, stamped with the time it was taken on the loop's clock.
  virtual const estimation::Observation& track() = 0;
  /// The frame grab() took; null for sources without images.
  virtual const Frame* frame() const = 0;
  /// Frames lost by the source so far.
  virtual std::int64_t droppedFrames() const = 0;
};

}  // namespace ferro::hardware
