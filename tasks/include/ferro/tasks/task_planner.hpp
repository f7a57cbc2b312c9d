#pragma once
// What to do next (issue 15): from where the droplet and every object are now, the next steps
// towards the task's goals, planned afresh whenever a step ends, an object is knocked, or one
// is lost and found again.
//   sort, arrange: the unfinished object whose work is shortest (the droplet's route to behind
//     it plus the push) is pushed next: to its target, or to the free place of its pile nearest
//     to it; along a straight line when that stays clear of everything else, else along a
//     route round it. The droplet gets behind it along a route round every object (itself
//     included) and obstacle. An object the undeformed droplet cannot get behind (in a slot
//     narrower than the droplet) is poked: the droplet, stretched along the push, sweeps in
//     from the slot's open end, tip first.
//   separate: the two nearest named objects still too close are split by a sweep of the
//     stretched droplet through their contact, across the line of their centres, tip first.
//   When no object can be pushed, poked or split (clutter: the point behind each lies within
//   a neighbour's clearance), room is made: the shortest push that moves a neighbour out of
//   the droplet's place and lane behind an object; when there is none either (a cluster), the
//   tightest pair of unfinished objects is split by a sweep, as a separation is.
//   An arrange may aim past an object's target (aim offsets: where its pushes fall short).
//   Making room, moving an object to where the droplet can get behind it and splitting a
//   cluster prepare later pushes (TaskStep::prepares): they are not meant to bring their objects
//   nearer their goals.
// Each step is a route (the droplet to a point round everything), a push (an object along a
// path, by the transport controller) or a sweep (the droplet along a straight line, stretched
// along it, by the tracking controller).

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/tasks/route_planner.hpp"
#include "ferro/tasks/task_goals.hpp"
#include "ferro/tasks/task_settings.hpp"

namespace ferro::tasks {

/// kBackOff: after a push or a sweep, the droplet leaves what it worked on the way it came,
/// keeping its shape (a droplet relaxing to round, or turning, beside an object would push it).
enum class StepKind { kRoute, kPush, kSweep, kBackOff };
const char* toString(StepKind kind);

struct TaskStep {
  StepKind kind = StepKind::kRoute;
  /// The objects the step is meant to move, bit i for object i (a route moves none).
  unsigned objects = 0;
  /// kPush: the object pushed; kSweep: the one it is aimed at (-1 for a route).
  int object = -1;
  /// kRoute and kSweep: the droplet's way; kPush: the object's, from where it is to its goal.
  std::vector<Vec2> points;
  /// kSweep, kBackOff: the droplet's aspect ratio (1: round) and its long axis's angle [rad]
  /// (a sweep's along its way).
  double sigma = 1.0;
  double axis_rad = 0.0;
  /// The time the step should take at the task's speed [s].
  double planned_s = 0.0;
  /// kPush: done with the object this close to the path's end, or the transport controller's
  /// own done tolerance where that is finer (infinity: the controller's) [m].
  double done_tolerance_m = std::numeric_limits<double>::infinity();
  /// The step prepares a later push rather than taking its object towards its goal: a neighbour
  /// pushed out of the way, an object pushed to where the droplet can get behind it, a cluster
  /// split. Such a step costs its objects an attempt only when it fails, not for leaving them
  /// no nearer their goals (TaskController: the sort of eight gave objects up that had only been
  /// moved aside for others).
  bool prepares = false;
};

struct Plan {
  enum class Status { kSteps, kDone, kStuck };
  Status status = Status::kStuck;
  std::vector<TaskStep> steps;
  /// kStuck: why nothing can be done.
  std::string reason;
};

class TaskPlanner {
 public:
  /// Throws std::invalid_argument for settings that cannot work.
  TaskPlanner(const Rig& rig, const Scene& scene, const TaskGoals& goals, const TaskSettings& settings);

  /// The next steps from the droplet's position and the objects' (`seen[i]`: object i's
  /// position is known). `attempts[i]`: the steps already spent on object i; an object at
  /// max_attempts is given up. Objects not seen are neither worked on nor avoided.
  Plan plan(const Vec2& droplet, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
            const std::array<int, kMaxObjects>& attempts);
  /// The same, an arrange pushing object i to its target plus `aim_offsets[i]` (where pushes
  /// have been falling short of it; TaskSettings::arrange_aim_limit_m).
  Plan plan(const Vec2& droplet, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
            const std::array<int, kMaxObjects>& attempts, const ObjectPositions& aim_offsets);

  /// The places of a sort pile inside `region` for objects of radius r: its centre, then rings
  /// outwards, neighbours pile_gap_m apart, each pile_inset_m inside the edge, none within reach
  /// of an obstacle.
  std::vector<Vec2> pilePlaces(const Region& region, double radius_m) const;

  /// Where the droplet at `from`, done with a step, backs off to: `distance_m` along `away`, or
  /// turned from it by up to 90° where that leaves the round droplet clearer of the objects and
  /// the obstacles (it relaxes to round as the next route begins, up to a millimetre wider
  /// sideways): the first turn, smallest first, that leaves it the push clearance, else the
  /// clearest.
  Vec2 backOffEnd(const Vec2& from, const Vec2& away, double distance_m, const ObjectPositions& at,
                  const std::array<bool, kMaxObjects>& seen) const;

  const TaskGoals& goals() const { return goals_; }
  RoutePlanner& routes() { return routes_; }

 private:
  struct Candidate {
    double cost = 0.0;
    std::vector<TaskStep> steps;
  };
  /// The bodies to keep clear of: the obstacles and the seen objects but those in `except`.
  std::vector<Obstacle> bodies(const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
                               unsigned except) const;
  /// Where object o should go (arrange: its target plus its aim offset; sort: its pile's free
  /// place nearest to it).
  bool goalOf(int o, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen, const Vec2& aim_offset,
              Vec2& goal);
  /// Object o's way to `goal`: straight when that is clear of everything else, else round it.
  bool pushWay(int o, const Vec2& goal, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
               std::vector<Vec2>& path);
  /// The done tolerance of the task's pushes (TaskStep::done_tolerance_m): an arrange's finer
  /// one, else infinity (the transport controller's own).
  double pushDoneTolerance() const;
  /// Where the droplet stands to push object o, at p, in `direction`.
  Vec2 stagingFor(int o, const Vec2& p, const Vec2& direction) const;
  /// The lane the round droplet sweeps while it pushes object o straight from `from` to `to`:
  /// from where it stands behind o to where it stops behind o at `to`.
  Obstacle laneOf(int o, const Vec2& from, const Vec2& to) const;
  /// A push of object o along `points`, at the task's speed.
  TaskStep pushStep(int o, std::vector<Vec2> points) const;
  /// The clearance a push of object o, at p, must keep from `others`: the push clearance, or
  /// less for an object already closer (it may leave by a way that gets no closer).
  double leaveClearance(int o, const Vec2& p, const std::vector<Obstacle>& others) const;
  /// The steps that take object o to `goal`, or false.
  bool planPush(int o, const Vec2& goal, const Vec2& droplet, const ObjectPositions& at,
                const std::array<bool, kMaxObjects>& seen, Candidate& out, std::string& why);
  /// Each straight push of object j from p in one of a few directions, from_m to at most
  /// kAsideMaxM long, that starts from where the droplet can stand behind it (clear of
  /// `everything`) and keeps its way and the droplet's lane clear of `others`: visit(behind, t,
  /// q) for each, shortest first in a direction; it returns true to leave that direction.
  template <typename Visit>
  void forEachSidePush(int j, const Vec2& p, const std::vector<Obstacle>& others,
                       const std::vector<Obstacle>& everything, double from_m, Visit&& visit) const;
  /// The steps that push object o, from a side the droplet can get behind, to the nearest place
  /// from which the droplet could get behind it towards `goal` (at most kAsideMaxM away), or false.
  bool planReposition(int o, const Vec2& goal, const Vec2& droplet, const ObjectPositions& at,
                      const std::array<bool, kMaxObjects>& seen, Candidate& out);
  /// The steps that split objects i and j, or false: a sweep whose droplet's centre ends
  /// `overrun_m` past their contact (negative: short of it, the tip in between).
  bool planSplit(int i, int j, const Vec2& droplet, const ObjectPositions& at,
                 const std::array<bool, kMaxObjects>& seen, double overrun_m, Candidate& out, std::string& why);
  /// The steps that make room to push object o to `goal` later, or false: a neighbour pushed
  /// out of where the droplet would stand behind o and of the lane it would push o along.
  bool planMakeRoom(int o, const Vec2& goal, const Vec2& droplet, const ObjectPositions& at,
                    const std::array<bool, kMaxObjects>& seen, const std::array<int, kMaxObjects>& attempts,
                    Candidate& out);
  /// Object j, in its goal at `at`, would not be at q (room is not made by undoing what is done).
  bool leavesItsGoal(int j, const ObjectPositions& at, const Vec2& q) const;
  /// Object j at q is out of where the droplet stands (`stand`) and of the lane it sweeps.
  bool outOfTheWay(int j, const Vec2& q, const Obstacle& stand, const Obstacle& lane) const;
  /// The shortest push of object j, in one of a few directions from behind it, that ends out of
  /// `stand` and `lane`, clear of everything else and outside the others' goals; or false.
  bool planAside(int j, const Obstacle& stand, const Obstacle& lane, const Vec2& droplet, const ObjectPositions& at,
                 const std::array<bool, kMaxObjects>& seen, Candidate& out);
  /// Object j left at q would stand in another object's goal (a sort region not its own, an
  /// arrange target not its own).
  bool inOthersGoal(int j, const Vec2& q) const;
  /// A route of the undeformed droplet to `to` round the bodies; appended to `out` with its length.
  bool planRoute(const Vec2& from, const Vec2& to, const std::vector<Obstacle>& bodies, Candidate& out);

  const Rig& rig_;
  const Scene& scene_;
  const TaskGoals& goals_;
  TaskSettings settings_;
  RoutePlanner routes_;
  double droplet_radius_m_;
};

double polylineLength(const std::vector<Vec2>& points);

/// A push or sweep that ended done, its objects from `before` (when it was planned) to `after`,
/// made progress: it brought its object at least `progress_m` nearer its goal — or, one that
/// prepares (TaskStep::prepares), did what it was for: a push did (it is done only where it was
/// planned to end), a split left its pair at least `progress_m` further apart (objects that close
/// up again were not split). A step without progress costs its objects an attempt.
bool madeProgress(const TaskStep& step, const TaskGoals& goals, const ObjectPositions& before,
                  const ObjectPositions& after, double progress_m);

}  // namespace ferro::tasks
