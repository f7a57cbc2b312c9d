#pragma once
// A ball-transport task as one estimate shows it, and the approach both transport controllers
// share (state A of paper III.B): where the ball is along its path and how far off it, whether
// it still touches the droplet, whether it has arrived, and a reference point (the carrot) that
// leads the droplet round the ball to the staging point behind it. "The ball" is the scene's
// object the push is of (Estimate::objects[object()], of its own radius): object 0 for the
// one-ball transport, any for a task layer's pushes (PushController).

#include <memory>

#include "ferro/model/contact.hpp"
#include "ferro/model/estimate.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/mpc/transport_geometry.hpp"
#include "ferro/mpc/transport_settings.hpp"

namespace ferro::mpc {

class BallTask {
 public:
  /// `staging_reach_m`: how far the droplet reaches towards the ball along the path when it
  /// arrives behind it (its half-width across the long axis if it comes oriented to push, its
  /// half-length if its orientation is not known). Pushes object `object` of radius
  /// `radius_m` (retarget). Throws std::invalid_argument for settings that cannot work and as
  /// retarget does.
  BallTask(const Rig& rig, std::shared_ptr<const control::Path> path, const TransportApproachSettings& settings,
           double staging_reach_m, int object, double radius_m);

  /// A new push: object `object` (an index into Estimate::objects) of radius `radius_m` along
  /// `path`, from the start (reset), done within `done_tolerance_m` of the path's end. Throws
  /// std::invalid_argument for a null path, a path without an end (the task could never
  /// complete), an index outside [0, kMaxObjects), a radius or a tolerance that is not > 0.
  void retarget(std::shared_ptr<const control::Path> path, int object, double radius_m, double done_tolerance_m);

  /// Takes in this cycle's estimate; false when it shows no ball (nothing else is then valid).
  bool observe(const Estimate& estimate, double t_s);
  void reset();

  /// The pushed object's index.
  int object() const { return object_; }

  const control::Path& path() const { return *path_; }
  /// The path's speed [m/s]: the pace the ball is pushed at.
  double speed() const { return speed_; }
  /// The path's frame at the ball's progress, and the ball's signed offset d from the path.
  const PathFrame& frame() const { return frame_; }
  double offset() const { return frame_.offsetOf(ball_); }
  double progress() const { return progress_.arcLength(); }
  /// The direction the ball is pushed in (TransportApproachSettings::return_lookahead_m): the
  /// path's tangent at the ball, or turned from it towards the path.
  const Vec2& pushDirection() const { return push_direction_; }
  /// The same for the ball's present offset where the path has the frame f (a point of the
  /// path ahead, for a plan).
  Vec2 pushDirectionAt(const PathFrame& f) const;
  const Vec2& ball() const { return ball_; }
  const Vec2& droplet() const { return droplet_; }
  /// The ball is within the push's done tolerance of the end of the path (along it).
  bool done() const;
  /// Gap between the estimated footprint's and the ball's surfaces [m].
  double gap() const { return gap_; }
  /// The droplet is behind the ball (upstream along the push direction).
  bool behind() const;
  /// The ball has been away from the droplet (too far, or not ahead of it) for detach_time_s
  /// since the push began.
  bool detached() const;
  /// A push begins: the ball has not been away from the droplet yet.
  void startPush() { away_since_s_ = -1.0; }

  /// Starts an approach with the carrot at the droplet.
  void startApproach();
  /// Moves the carrot one cycle towards the next approach waypoint and returns it.
  const Vec2& approachCarrot(double dt_s);
  Vec2 stagingPoint() const;
  /// The droplet is within arrive_tolerance_m of the staging point.
  bool arrived() const;

  double ballRadius() const { return ball_radius_m_; }
  /// The footprint's semi-axes at push_sigma.
  double pushSemiMajor() const { return push_a_m_; }
  double pushSemiMinor() const { return push_b_m_; }
  const TransportApproachSettings& settings() const { return settings_; }
  const ContactSettings& contact() const { return contact_; }

 private:
  std::shared_ptr<const control::Path> path_;
  TransportApproachSettings settings_;
  double speed_ = 0.0;
  double footprint_radius_m_;
  double staging_reach_m_;
  int object_ = 0;
  double ball_radius_m_ = 0.0;
  double done_tolerance_m_ = 0.0;
  double push_a_m_, push_b_m_;
  ContactSettings contact_;
  ApproachGeometry approach_;
  PathProgress progress_;
  PathFrame frame_;
  Vec2 push_direction_ = Vec2::UnitX();
  Vec2 droplet_ = Vec2::Zero();
  Vec2 ball_ = Vec2::Zero();
  double gap_ = 0.0;
  /// Since when the ball has looked away from the droplet; negative: it does not.
  double away_since_s_ = -1.0;
  double t_s_ = 0.0;
  Vec2 carrot_ = Vec2::Zero();
};

}  // namespace ferro::mpc
