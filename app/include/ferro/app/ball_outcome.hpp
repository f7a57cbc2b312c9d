#pragma once
// How a transport task went (design §8 summary.json): the ball's distance from its path from its
// first push to completion, its progress along the path, whether and when it reached the end,
// and its speed along the path meanwhile. Fed the ball's position every cycle (the plant's true
// one on the simulated rig).

#include <memory>

#include "ferro/model/types.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/mpc/transport_geometry.hpp"

namespace ferro::app {

class BallOutcome {
 public:
  /// The ball counts as pushed once it is this far from where it was first seen [m]: four
  /// standard deviations of the camera's noise.
  static constexpr double kFirstPushM = 0.2e-3;
  /// The task is complete once the ball's progress is this close to the path's end [m].
  static constexpr double kCompletionToleranceM = 0.5e-3;

  /// `path` must not be null.
  explicit BallOutcome(std::shared_ptr<const control::Path> path);

  /// Takes the ball's position at t; true when this cycle's cross-track error counts (after the
  /// first push, up to and including the cycle of completion).
  bool observe(double t_s, const Vec2& ball);

  /// Distance from the ball to the path at its current progress [m].
  double crossTrack() const { return progress_.crossTrack(); }
  /// Arc length reached over the path's length, in [0, 1].
  double progress() const;
  bool completed() const { return completed_; }
  /// Seconds from the first push to completion; NaN when not complete.
  double timeToComplete() const;
  /// Arc length gained from the first push to completion (or the last cycle) over the time it
  /// took [m/s]; NaN before a push.
  double speed() const;
  /// When the ball was first pushed [s]; NaN if never.
  double firstPushTime() const;

 private:
  std::shared_ptr<const control::Path> path_;
  mpc::PathProgress progress_;
  Vec2 start_ = Vec2::Zero();
  bool pushed_ = false;
  bool completed_ = false;
  double push_t_s_ = 0.0;
  double push_s_m_ = 0.0;
  double end_t_s_ = 0.0;
  double end_s_m_ = 0.0;
};

}  // namespace ferro::app
