#pragma once
// Settings of the task layer (the `tasks` section of the controller settings file;
// config/controllers.yaml states every default, docs/tasks.md explains them).

#include "ferro/tasks/route_planner.hpp"

namespace ferro::tasks {

struct TaskSettings {
  /// Gap the droplet's undeformed disc keeps from every object and obstacle on its routes [m]:
  /// more than the estimate's error and the tracking error of a move together, and than the
  /// stretch of a droplet the tracking NMPC moves with a strong field (σ ≈ 2.3 reaches 1.3 mm
  /// beyond the round disc: at 1.0 mm a route of the small sort touched the next object).
  double route_clearance_m = 1.5e-3;
  /// Gap a pushed object's path keeps from the other objects and the obstacles [m].
  double push_clearance_m = 0.6e-3;
  /// Gap between the droplet's and the object's surfaces where a route ends behind it [m]; at
  /// least route_clearance_m, or the end of the route would be too close to the object.
  double staging_gap_m = 2.0e-3;
  /// The droplet's speed along a route [m/s].
  double route_speed_m_s = 4e-3;
  /// A route has arrived within this distance of its end [m].
  double arrive_tolerance_m = 0.6e-3;
  /// An object nobody works on that has moved this far since the plan was made was knocked:
  /// the plan is made again [m] (the 0.5 mm a run counts as disturbed).
  double knock_distance_m = 0.5e-3;
  /// A step is given up (and planned again) when it takes longer than its planned time times
  /// step_time_factor plus step_extra_s.
  double step_time_factor = 3.0;
  double step_extra_s = 10.0;
  /// A push whose object, with the droplet in contact, has come no nearer the push's end by
  /// push_stall_progress_m for push_stall_s has stalled: it ends at once — done when the object
  /// is already in its goal, else given up and planned again — instead of when late. (The
  /// transport NMPC's model has no rolling friction: at the end of a push it can press too
  /// softly to move the ball its last tenths of a millimetre; the arrange of four waited 14 s
  /// with y1 0.23 mm from its place, inside the 0.3 mm tolerance.)
  double push_stall_s = 4.0;
  double push_stall_progress_m = 0.02e-3;
  /// No push shorter than this is planned [m]: the transport controllers are done with a push
  /// within their done tolerance (0.2 mm) of its end, so a shorter one ends before it begins and
  /// costs its object an attempt (the sort of eight gave a 3 mm disc up so, planning it a 0.198 mm
  /// side push four times in 2 s). More than the transport's done tolerance (checked when read);
  /// an arrange's pushes, done finer (arrange_done_fraction), may be as short as their tolerance.
  double min_push_m = 0.25e-3;
  /// Pushes of one object (sweeps of one pair) before the task gives it up.
  int max_attempts = 4;
  /// A push whose controller has had to approach again this many times is given up.
  int max_approaches = 4;
  /// Steps of a whole task before it is given up: bounds a task that cannot converge.
  /// A push takes three steps (route, push, back-off); clutter adds knocks and room made (the
  /// sort of eight reached 60 steps with four objects done).
  int max_steps = 150;
  /// How far the droplet backs off after a push, along the push's last direction [m]; a sweep
  /// is backed off along its whole way.
  double back_off_m = 1.5e-3;
  /// An arrange's pushes are done with their object this fraction of the task's tolerance from
  /// the push's end: the transport's own done tolerance (0.2 mm) is two thirds of the usual 0.3 mm
  /// and would leave the push's side error and the floor no margin.
  double arrange_done_fraction = 0.3;
  /// An arrange's push aims past its object's target by what the object's last push fell short
  /// of it (or overshot, towards it), summed over its pushes, up to this far [m]: the floor's
  /// rolling resistance and slope stop a ball short of where the push model sends it, and by as
  /// much again the next time (the arrange of four: 0.22–0.35 mm short, four times, given up).
  double arrange_aim_limit_m = 1.0e-3;
  /// Sweeps (separating touching objects, poking one out of a slot): the droplet stretched to
  /// this aspect ratio with its long axis along its motion, tip first.
  double sweep_sigma = 3.0;
  /// How far past the objects' contact a separating sweep goes, beyond the droplet's tip [m].
  double sweep_overrun_m = 1.5e-3;
  /// Least gap between the stretched droplet's sides and the obstacles along a sweep [m].
  double sweep_clearance_m = 0.2e-3;
  /// Places of a sort pile: gap between neighbours' surfaces [m], and how far inside the
  /// region's edge a place's centre lies [m].
  double pile_gap_m = 0.8e-3;
  double pile_inset_m = 0.5e-3;
  /// How long the task holds still for an object it works on that the camera lost [s].
  double lost_wait_s = 2.0;
  /// After a knock the task holds still until every object moves slower than this [m/s] (the
  /// estimate's speed of an object at rest stays below it), or for at most settle_wait_s [s].
  double settle_speed_m_s = 0.3e-3;
  double settle_wait_s = 2.0;
  RoutePlannerSettings route;
};

}  // namespace ferro::tasks
