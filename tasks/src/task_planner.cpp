#include "ferro/tasks/task_planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "ferro/model/deformation.hpp"
#include "ferro/tasks/clearance.hpp"

namespace ferro::tasks {
namespace {

constexpr double kMm = 1e-3;
/// How far back along a poke's line its start is looked for, and in what steps [m].
constexpr double kPokeSearchM = 25e-3;
constexpr double kPokeSearchStepM = 0.5e-3;
/// When no way behind an object leads to its goal: pushes of at most kSidePushM in one of
/// kSideDirections directions that bring it nearer [m].
constexpr int kSideDirections = 16;
constexpr double kSidePushM = 3e-3;
/// Making room: an object pushed aside goes at most kAsideMaxM, tried in steps of kAsideStepM [m].
constexpr double kAsideMaxM = 6e-3;
constexpr double kAsideStepM = 0.5e-3;
/// Moving an object to where the droplet can get behind it: at least kRepositionMinM (less is
/// within the tracker's and the push's error), of the cheapest places at most
/// kRepositionChecks checked for the way on (each check may plan a way round: a fraction of a
/// millisecond).
constexpr double kRepositionMinM = 1e-3;
constexpr int kRepositionChecks = 8;
/// The turns from straight back a back-off tries, smallest first [rad]: 0, ±30, ±60, ±90°.
constexpr std::array<double, 7> kBackOffTurnsRad = {0.0, M_PI / 6, -M_PI / 6, M_PI / 3, -M_PI / 3, M_PI / 2, -M_PI / 2};

unsigned bit(int object) { return 1u << static_cast<unsigned>(object); }

/// Direction k of kSideDirections round the circle.
Vec2 sideDirection(int k) {
  const double angle = 2.0 * M_PI * k / kSideDirections;
  return Vec2(std::cos(angle), std::sin(angle));
}

}  // namespace

const char* toString(StepKind kind) {
  switch (kind) {
    case StepKind::kRoute:
      return "route";
    case StepKind::kPush:
      return "push";
    case StepKind::kSweep:
      return "sweep";
    case StepKind::kBackOff:
      return "back-off";
  }
  return "unknown";
}

double polylineLength(const std::vector<Vec2>& points) {
  double length = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

TaskPlanner::TaskPlanner(const Rig& rig, const Scene& scene, const TaskGoals& goals, const TaskSettings& settings)
    : rig_(rig),
      scene_(scene),
      goals_(goals),
      settings_(settings),
      routes_(rig.usableDishRadiusM(), settings.route, rig.usableView()),
      droplet_radius_m_(rig.droplet.footprint_radius_m) {
  const bool positive = settings.route_clearance_m >= 0.0 && settings.push_clearance_m >= 0.0 &&
                        settings.staging_gap_m > 0.0 && settings.route_speed_m_s > 0.0 && settings.pile_gap_m >= 0.0 &&
                        settings.pile_inset_m >= 0.0 && settings.sweep_overrun_m >= 0.0;
  if (!positive) throw std::invalid_argument("TaskPlanner: gaps, clearances and speeds must not be negative");
  if (settings.staging_gap_m < settings.route_clearance_m) {
    throw std::invalid_argument("TaskPlanner: the staging gap must be at least the route clearance");
  }
  if (!(settings.sweep_sigma > 1.0 && settings.sweep_sigma < rig.deformation.sigma_max)) {
    throw std::invalid_argument("TaskPlanner: sweep_sigma must lie in (1, sigma_max)");
  }
  if (!(goals.task().speed_m_s > 0.0)) throw std::invalid_argument("TaskPlanner: the task's speed must be > 0");
  if (!(settings.arrange_done_fraction > 0.0 && settings.arrange_done_fraction <= 1.0)) {
    throw std::invalid_argument("TaskPlanner: arrange_done_fraction must lie in (0, 1]");
  }
}

std::vector<Obstacle> TaskPlanner::bodies(const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
                                          unsigned except) const {
  std::vector<Obstacle> bodies(scene_.obstacles.begin(), scene_.obstacles.end());
  for (int i = 0; i < goals_.objectCount(); ++i) {
    if (seen[static_cast<size_t>(i)] && (except & bit(i)) == 0) {
      bodies.push_back(discBody(at[static_cast<size_t>(i)], goals_.radius(i)));
    }
  }
  return bodies;
}

Vec2 TaskPlanner::backOffEnd(const Vec2& from, const Vec2& away, double distance_m, const ObjectPositions& at,
                             const std::array<bool, kMaxObjects>& seen) const {
  const std::vector<Obstacle> everything = bodies(at, seen, 0u);
  Vec2 clearest = from + away * distance_m;
  double most = -std::numeric_limits<double>::infinity();
  for (const double turn_rad : kBackOffTurnsRad) {
    const Vec2 to = from + Eigen::Rotation2Dd(turn_rad) * away * distance_m;
    const double clearance = routes_.clearanceAt(to, droplet_radius_m_, everything);
    if (clearance >= settings_.push_clearance_m) return to;
    if (clearance > most) {
      most = clearance;
      clearest = to;
    }
  }
  return clearest;
}

std::vector<Vec2> TaskPlanner::pilePlaces(const Region& region, double radius_m) const {
  const double spacing = 2.0 * radius_m + settings_.pile_gap_m;
  const double reach = region.radius_m - settings_.pile_inset_m;
  std::vector<Vec2> places;
  if (reach < 0.0) return places;
  const int rings = static_cast<int>(std::ceil(reach / spacing)) + 1;
  for (int j = -rings; j <= rings; ++j) {
    for (int i = -rings; i <= rings; ++i) {
      const Vec2 q = region.center + spacing * Vec2(i + 0.5 * j, j * std::sqrt(3.0) / 2.0);
      if ((q - region.center).norm() > reach) continue;
      bool clear = routes_.clearanceAt(q, radius_m, {}) >= 0.0;
      for (const Obstacle& obstacle : scene_.obstacles) {
        clear = clear && sweptGap(q, q, radius_m, obstacle) >= settings_.push_clearance_m;
      }
      if (clear) places.push_back(q);
    }
  }
  std::stable_sort(places.begin(), places.end(), [&](const Vec2& a, const Vec2& b) {
    return (a - region.center).squaredNorm() < (b - region.center).squaredNorm();
  });
  return places;
}

bool TaskPlanner::goalOf(int o, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
                         const Vec2& aim_offset, Vec2& goal) {
  const ManipulationTask& task = goals_.task();
  if (task.kind == ManipulationKind::kArrange) {
    goal = task.targets[static_cast<size_t>(goals_.targetOf(o))].to + aim_offset;
    return true;
  }
  const Region& region = task.goals[static_cast<size_t>(goals_.sortGoalOf(o))].region;
  const Vec2& p = at[static_cast<size_t>(o)];
  double best = std::numeric_limits<double>::infinity();
  // Free: no neighbour within half the pile's gap of an object there, and none within the push
  // clearance, which a push's way keeps to its end (pushWay). A place a neighbour ended a push
  // 0.47 mm from was taken as free and then had no way to it, every plan again, until the task
  // ran out of time (the sort round a wall and a post).
  const double least_gap = std::max(settings_.pile_gap_m / 2.0, settings_.push_clearance_m);
  for (const Vec2& q : pilePlaces(region, goals_.radius(o))) {
    bool free = true;
    for (int j = 0; j < goals_.objectCount() && free; ++j) {
      if (j == o || !seen[static_cast<size_t>(j)]) continue;
      free = (q - at[static_cast<size_t>(j)]).norm() >= goals_.radius(o) + goals_.radius(j) + least_gap;
    }
    if (free && (q - p).norm() < best) {
      best = (q - p).norm();
      goal = q;
    }
  }
  return std::isfinite(best);
}

bool TaskPlanner::planRoute(const Vec2& from, const Vec2& to, const std::vector<Obstacle>& obstacles, Candidate& out) {
  const std::optional<std::vector<Vec2>> route =
      routes_.plan(from, to, droplet_radius_m_, settings_.route_clearance_m, obstacles);
  if (!route) return false;
  TaskStep step;
  step.kind = StepKind::kRoute;
  step.points = *route;
  step.planned_s = polylineLength(step.points) / settings_.route_speed_m_s;
  out.cost += polylineLength(step.points);
  out.steps.push_back(std::move(step));
  return true;
}

bool TaskPlanner::pushWay(int o, const Vec2& goal, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
                          std::vector<Vec2>& path) {
  const Vec2& p = at[static_cast<size_t>(o)];
  const double r = goals_.radius(o);
  const std::vector<Obstacle> others = bodies(at, seen, bit(o));
  if (routes_.legClearance(p, goal, r, others) >= settings_.push_clearance_m) {
    path = {p, goal};
    return true;
  }
  const std::optional<std::vector<Vec2>> around = routes_.plan(p, goal, r, settings_.push_clearance_m, others);
  if (!around) return false;
  path = *around;
  return true;
}

Vec2 TaskPlanner::stagingFor(int o, const Vec2& p, const Vec2& direction) const {
  return p - direction * (goals_.radius(o) + droplet_radius_m_ + settings_.staging_gap_m);
}

Obstacle TaskPlanner::laneOf(int o, const Vec2& from, const Vec2& to) const {
  const Vec2 direction = (to - from).normalized();
  Obstacle lane = discBody(stagingFor(o, from, direction), droplet_radius_m_);
  lane.to = to - direction * (goals_.radius(o) + droplet_radius_m_);
  return lane;
}

TaskStep TaskPlanner::pushStep(int o, std::vector<Vec2> points) const {
  TaskStep push;
  push.kind = StepKind::kPush;
  push.object = o;
  push.objects = bit(o);
  push.planned_s = polylineLength(points) / goals_.task().speed_m_s;
  push.points = std::move(points);
  push.done_tolerance_m = pushDoneTolerance();
  return push;
}

double TaskPlanner::pushDoneTolerance() const {
  return goals_.task().kind == ManipulationKind::kArrange ? settings_.arrange_done_fraction * goals_.task().tolerance_m
                                                          : std::numeric_limits<double>::infinity();
}

double TaskPlanner::leaveClearance(int o, const Vec2& p, const std::vector<Obstacle>& others) const {
  return std::min(settings_.push_clearance_m, sweptGap(p, p, goals_.radius(o), others));
}

bool TaskPlanner::planPush(int o, const Vec2& goal, const Vec2& droplet, const ObjectPositions& at,
                           const std::array<bool, kMaxObjects>& seen, Candidate& out, std::string& why) {
  const Vec2& p = at[static_cast<size_t>(o)];
  const double r = goals_.radius(o);
  const std::string& id = scene_.objects[static_cast<size_t>(o)].id;
  const double speed = goals_.task().speed_m_s;
  std::vector<Vec2> path;
  if (!pushWay(o, goal, at, seen, path)) {
    why = fmt::format("object {} has no way to ({:.1f}, {:.1f}) mm clear of the others", id, goal.x() / kMm,
                      goal.y() / kMm);
    return false;
  }
  const Vec2 staging = stagingFor(o, p, (path[1] - path[0]).normalized());
  // The push, by the transport controller, from behind the object.
  TaskStep push = pushStep(o, path);
  const std::vector<Obstacle> everything = bodies(at, seen, 0u);
  Candidate reached;
  if (routes_.clearanceAt(staging, droplet_radius_m_, everything) >= settings_.route_clearance_m &&
      planRoute(droplet, staging, everything, reached)) {
    out.cost = reached.cost + polylineLength(path);
    out.steps = std::move(reached.steps);
    out.steps.push_back(std::move(push));
    return true;
  }
  // The undeformed droplet cannot get behind it: poke it out, the stretched droplet sweeping
  // in along the straight line to the goal from where the round droplet still fits.
  const Vec2 line = (goal - p).normalized();
  const Footprint stretched =
      Footprint::fromSigma(Vec2::Zero(), line, settings_.sweep_sigma, rig_.droplet.footprint_radius_m);
  const std::vector<Obstacle> poke_others = bodies(at, seen, bit(o));
  for (double back = r + stretched.a + settings_.staging_gap_m; back <= kPokeSearchM; back += kPokeSearchStepM) {
    const Vec2 start = p - line * back;
    if (routes_.clearanceAt(start, droplet_radius_m_, everything) < settings_.route_clearance_m) continue;
    const Vec2 end = goal - line * (r + stretched.a);
    if (routes_.legClearance(start, end, stretched.b, poke_others) < settings_.sweep_clearance_m) break;
    Candidate poke;
    if (!planRoute(droplet, start, everything, poke)) break;
    TaskStep sweep;
    sweep.kind = StepKind::kSweep;
    sweep.object = o;
    sweep.objects = bit(o);
    sweep.points = {start, end};
    sweep.sigma = settings_.sweep_sigma;
    sweep.axis_rad = std::atan2(line.y(), line.x());
    sweep.planned_s = (end - start).norm() / speed;
    out.cost = poke.cost + (end - start).norm();
    out.steps = std::move(poke.steps);
    out.steps.push_back(std::move(sweep));
    return true;
  }
  // Neither: first a push, from a side the droplet can get behind, to where it can get behind
  // the object towards its goal (beside a wall, the way on may lie away from the goal) — not for
  // an object that near its goal, which such a push would take further away than it is.
  if ((goal - p).norm() > kAsideMaxM && planReposition(o, goal, droplet, at, seen, out)) return true;
  // Else a shorter push nearer the goal from a side the droplet can get behind (a ball poked
  // out of a slot lies at its corner, where every way to the goal is blocked), to the point of
  // its line nearest the goal; one that ends the object in its goal before one that does not
  // (an arrange's last correction from below a row, its neighbour in the way of a push along it).
  bool found = false;
  bool found_in_goal = false;
  // An object already closer to something than a push keeps (at a slot's corner) may leave it
  // by a way that gets no closer.
  const double leave_clearance = leaveClearance(o, p, poke_others);
  // An arrange's pushes end finer than the transport's (pushStep): its corrections from a side
  // may be as short as that.
  const double least_push = std::min(settings_.min_push_m, pushDoneTolerance());
  ObjectPositions pushed_at = at;
  for (int k = 0; k < kSideDirections; ++k) {
    const Vec2 side = sideDirection(k);
    const double along = (goal - p).dot(side);
    if (along <= 0.0) continue;
    const Vec2 to = p + side * std::min(kSidePushM, along);
    if ((to - p).norm() < least_push || routes_.legClearance(p, to, r, poke_others) < leave_clearance) {
      continue;
    }
    pushed_at[static_cast<size_t>(o)] = to;
    const bool in_goal = goals_.inGoal(o, pushed_at);
    if (found_in_goal && !in_goal) continue;
    const Vec2 behind = stagingFor(o, p, side);
    Candidate aside;
    if (routes_.clearanceAt(behind, droplet_radius_m_, everything) < settings_.route_clearance_m ||
        !planRoute(droplet, behind, everything, aside)) {
      continue;
    }
    aside.cost = (to - goal).norm() / kSidePushM * polylineLength(path) + aside.cost;
    if (found && in_goal == found_in_goal && aside.cost >= out.cost) continue;
    aside.steps.push_back(pushStep(o, {p, to}));
    out = std::move(aside);
    found = true;
    found_in_goal = in_goal;
  }
  if (found) return true;
  why = fmt::format("the droplet cannot get behind object {}, round or stretched", id);
  return false;
}

template <typename Visit>
void TaskPlanner::forEachSidePush(int j, const Vec2& p, const std::vector<Obstacle>& others,
                                  const std::vector<Obstacle>& everything, double from_m, Visit&& visit) const {
  const double r = goals_.radius(j);
  // An object touching another may leave it by a way that gets no closer.
  const double leave_clearance = leaveClearance(j, p, others);
  for (int k = 0; k < kSideDirections; ++k) {
    const Vec2 side = sideDirection(k);
    const Vec2 behind = stagingFor(j, p, side);
    if (routes_.clearanceAt(behind, droplet_radius_m_, everything) < settings_.route_clearance_m) continue;
    for (double t = from_m; t <= kAsideMaxM; t += kAsideStepM) {
      const Vec2 q = p + side * t;
      const Obstacle lane = laneOf(j, p, q);
      if (routes_.legClearance(p, q, r, others) < leave_clearance ||
          sweptGap(lane.from, lane.to, droplet_radius_m_, others) < settings_.push_clearance_m) {
        break;
      }
      if (visit(behind, t, q)) break;
    }
  }
}

bool TaskPlanner::planReposition(int o, const Vec2& goal, const Vec2& droplet, const ObjectPositions& at,
                                 const std::array<bool, kMaxObjects>& seen, Candidate& out) {
  const Vec2& p = at[static_cast<size_t>(o)];
  const double r = goals_.radius(o);
  const std::vector<Obstacle> others = bodies(at, seen, bit(o));
  const std::vector<Obstacle> everything = bodies(at, seen, 0u);
  // Every place the object can be pushed to (from behind, the droplet's lane clear) where the
  // droplet could stand behind it aiming at the first corner of its way from here, by the cost
  // of getting there and on; its own way on is checked for the cheapest few only (each may need
  // a way round).
  std::vector<Vec2> way;
  const Vec2 aim = pushWay(o, goal, at, seen, way) && way.size() > 2 ? way[1] : goal;
  struct Place {
    double estimate;
    Vec2 behind, to;
  };
  std::vector<Place> places;
  forEachSidePush(o, p, others, everything, kRepositionMinM, [&](const Vec2& behind, double t, const Vec2& to) {
    if (routes_.clearanceAt(to, r, others) >= settings_.push_clearance_m && !inOthersGoal(o, to) &&
        routes_.clearanceAt(stagingFor(o, to, (aim - to).normalized()), droplet_radius_m_, others) >=
            settings_.route_clearance_m) {
      places.push_back({(behind - droplet).norm() + t + (goal - to).norm(), behind, to});
    }
    return false;
  });
  std::sort(places.begin(), places.end(), [](const Place& a, const Place& b) { return a.estimate < b.estimate; });
  ObjectPositions moved_at = at;
  int checked = 0;
  for (const Place& place : places) {
    if (checked++ == kRepositionChecks) break;
    moved_at[static_cast<size_t>(o)] = place.to;
    std::vector<Vec2> onward;
    if (!pushWay(o, goal, moved_at, seen, onward)) continue;
    const Vec2 onwards = stagingFor(o, place.to, (onward[1] - onward[0]).normalized());
    if (routes_.clearanceAt(onwards, droplet_radius_m_, others) < settings_.route_clearance_m) continue;
    Candidate moved;
    if (!planRoute(droplet, place.behind, everything, moved)) continue;
    moved.cost += (place.to - p).norm() + polylineLength(onward);
    moved.steps.push_back(pushStep(o, {p, place.to}));
    moved.steps.back().prepares = true;
    out = std::move(moved);
    return true;
  }
  return false;
}

bool TaskPlanner::inOthersGoal(int j, const Vec2& q) const {
  const ManipulationTask& task = goals_.task();
  const double r = goals_.radius(j);
  if (task.kind == ManipulationKind::kSort) {
    for (std::size_t g = 0; g < task.goals.size(); ++g) {
      const Region& region = task.goals[g].region;
      if (static_cast<int>(g) != goals_.sortGoalOf(j) && (q - region.center).norm() <= region.radius_m + r) return true;
    }
  } else if (task.kind == ManipulationKind::kArrange) {
    for (const ArrangeTarget& target : task.targets) {
      if (target.object != j &&
          (q - target.to).norm() < r + goals_.radius(target.object) + settings_.push_clearance_m) {
        return true;
      }
    }
  }
  return false;
}

bool TaskPlanner::leavesItsGoal(int j, const ObjectPositions& at, const Vec2& q) const {
  if (!goals_.inGoal(j, at)) return false;
  ObjectPositions moved = at;
  moved[static_cast<size_t>(j)] = q;
  return !goals_.inGoal(j, moved);
}

bool TaskPlanner::outOfTheWay(int j, const Vec2& q, const Obstacle& stand, const Obstacle& lane) const {
  return sweptGap(q, q, goals_.radius(j), stand) >= settings_.route_clearance_m &&
         sweptGap(q, q, goals_.radius(j), lane) >= settings_.push_clearance_m;
}

bool TaskPlanner::planAside(int j, const Obstacle& stand, const Obstacle& lane, const Vec2& droplet,
                            const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen, Candidate& out) {
  const Vec2& p = at[static_cast<size_t>(j)];
  const double r = goals_.radius(j);
  const std::vector<Obstacle> others = bodies(at, seen, bit(j));
  const std::vector<Obstacle> everything = bodies(at, seen, 0u);
  bool found = false;
  forEachSidePush(j, p, others, everything, kAsideStepM, [&](const Vec2& behind, double t, const Vec2& q) {
    if (routes_.clearanceAt(q, r, others) < settings_.push_clearance_m || inOthersGoal(j, q) ||
        leavesItsGoal(j, at, q) || !outOfTheWay(j, q, stand, lane)) {
      return false;
    }
    Candidate aside;
    if (!planRoute(droplet, behind, everything, aside)) return true;
    aside.cost += t;
    if (!found || aside.cost < out.cost) {
      aside.steps.push_back(pushStep(j, {p, q}));
      aside.steps.back().prepares = true;
      out = std::move(aside);
      found = true;
    }
    return true;
  });
  return found;
}

bool TaskPlanner::planMakeRoom(int o, const Vec2& goal, const Vec2& droplet, const ObjectPositions& at,
                               const std::array<bool, kMaxObjects>& seen, const std::array<int, kMaxObjects>& attempts,
                               Candidate& out) {
  const Vec2& p = at[static_cast<size_t>(o)];
  std::vector<Vec2> path;
  if (!pushWay(o, goal, at, seen, path)) return false;
  // Where the droplet stands behind o and the lane it pushes o along.
  const Obstacle lane = laneOf(o, p, path[1]);
  const Obstacle stand = discBody(lane.from, droplet_radius_m_);
  bool found = false;
  // A neighbour in the way of the droplet, pushed out of it: worth it only when the obstacles
  // and the rim leave the droplet room there.
  if (routes_.clearanceAt(lane.from, droplet_radius_m_, scene_.obstacles) >= settings_.route_clearance_m &&
      sweptGap(p, path[1], goals_.radius(o), scene_.obstacles) >= settings_.push_clearance_m) {
    for (int j = 0; j < goals_.objectCount(); ++j) {
      const std::size_t k = static_cast<size_t>(j);
      if (j == o || !seen[k] || attempts[k] >= settings_.max_attempts || outOfTheWay(j, at[k], stand, lane)) continue;
      Candidate aside;
      if (planAside(j, stand, lane, droplet, at, seen, aside) && (!found || aside.cost < out.cost)) {
        out = std::move(aside);
        found = true;
      }
    }
  }
  return found;
}

bool TaskPlanner::planSplit(int i, int j, const Vec2& droplet, const ObjectPositions& at,
                            const std::array<bool, kMaxObjects>& seen, double overrun_m, Candidate& out,
                            std::string& why) {
  const Vec2& pi = at[static_cast<size_t>(i)];
  const Vec2& pj = at[static_cast<size_t>(j)];
  const Vec2 u = (pj - pi).normalized();
  const double ri = goals_.radius(i), rj = goals_.radius(j);
  const double gap = goals_.gap(i, j, at);
  const Vec2 contact = pi + u * (ri + std::max(gap, 0.0) / 2.0);
  const Vec2 across(-u.y(), u.x());
  const double speed = goals_.task().speed_m_s;
  const Footprint stretched =
      Footprint::fromSigma(Vec2::Zero(), across, settings_.sweep_sigma, rig_.droplet.footprint_radius_m);
  // The round droplet starts clear of both, on the line through the contact across theirs.
  const double r = std::max(ri, rj);
  const double reach = droplet_radius_m_ + r + settings_.route_clearance_m;
  const double back = std::sqrt(std::max(reach * reach - r * r, 0.0)) + settings_.staging_gap_m;
  const std::vector<Obstacle> everything = bodies(at, seen, 0u);
  const std::vector<Obstacle> others = bodies(at, seen, bit(i) | bit(j));
  bool found = false;
  for (const double side : {1.0, -1.0}) {
    const Vec2 start = contact - side * across * back;
    const Vec2 end = contact + side * across * overrun_m;
    if (routes_.legClearance(start, end + side * across * stretched.a, stretched.b, others) <
        settings_.sweep_clearance_m) {
      continue;
    }
    Candidate split;
    if (!planRoute(droplet, start, everything, split)) continue;
    TaskStep sweep;
    sweep.kind = StepKind::kSweep;
    sweep.object = i;
    sweep.objects = bit(i) | bit(j);
    sweep.points = {start, end};
    sweep.sigma = settings_.sweep_sigma;
    sweep.axis_rad = std::atan2(side * across.y(), side * across.x());
    sweep.planned_s = (end - start).norm() / speed;
    split.cost += (end - start).norm();
    split.steps.push_back(std::move(sweep));
    if (!found || split.cost < out.cost) out = std::move(split);
    found = true;
  }
  if (!found) {
    why = fmt::format("no clear sweep between objects {} and {}", scene_.objects[static_cast<size_t>(i)].id,
                      scene_.objects[static_cast<size_t>(j)].id);
  }
  return found;
}

bool madeProgress(const TaskStep& step, const TaskGoals& goals, const ObjectPositions& before,
                  const ObjectPositions& after, double progress_m) {
  if (!step.prepares) return goals.error(step.object, after) < goals.error(step.object, before) - progress_m;
  if (step.kind != StepKind::kSweep) return true;
  for (int j = 0; j < goals.objectCount(); ++j) {
    if (j == step.object || !((step.objects >> j) & 1u)) continue;
    if (goals.gap(step.object, j, after) < goals.gap(step.object, j, before) + progress_m) return false;
  }
  return true;
}

Plan TaskPlanner::plan(const Vec2& droplet, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
                       const std::array<int, kMaxObjects>& attempts) {
  ObjectPositions none;
  none.fill(Vec2::Zero());
  return plan(droplet, at, seen, attempts, none);
}

Plan TaskPlanner::plan(const Vec2& droplet, const ObjectPositions& at, const std::array<bool, kMaxObjects>& seen,
                       const std::array<int, kMaxObjects>& attempts, const ObjectPositions& aim_offsets) {
  Plan plan;
  if (goals_.complete(at)) {
    bool all_seen = true;
    for (int o = 0; o < goals_.objectCount(); ++o)
      all_seen = all_seen && (!goals_.concerns(o) || seen[static_cast<size_t>(o)]);
    if (all_seen) {
      plan.status = Plan::Status::kDone;
      return plan;
    }
  }
  std::vector<std::string> reasons;
  Candidate best;
  bool found = false;
  const auto consider = [&](Candidate& candidate) {
    if (!found || candidate.cost < best.cost) best = std::move(candidate);
    found = true;
  };
  const auto exhausted = [&](int o) {
    if (attempts[static_cast<size_t>(o)] < settings_.max_attempts) return false;
    reasons.push_back(fmt::format("object {} given up after {} attempts", scene_.objects[static_cast<size_t>(o)].id,
                                  attempts[static_cast<size_t>(o)]));
    return true;
  };
  for (int o = 0; o < goals_.objectCount(); ++o) {
    if (goals_.concerns(o) && !seen[static_cast<size_t>(o)]) {
      reasons.push_back(fmt::format("object {} is not in view", scene_.objects[static_cast<size_t>(o)].id));
    }
  }
  if (goals_.task().kind == ManipulationKind::kSeparate) {
    const std::vector<int>& named = goals_.task().separate;
    for (std::size_t a = 0; a < named.size(); ++a) {
      for (std::size_t b = a + 1; b < named.size(); ++b) {
        const int i = named[a], j = named[b];
        if (!seen[static_cast<size_t>(i)] || !seen[static_cast<size_t>(j)]) continue;
        const double gap = goals_.gap(i, j, at);
        if (gap >= goals_.task().min_gap_m || exhausted(i) || exhausted(j)) continue;
        Candidate split;
        std::string why;
        if (planSplit(i, j, droplet, at, seen, settings_.sweep_overrun_m, split, why)) {
          // The closest pair first: the droplet fits between others only once they are apart.
          split.cost = gap;
          consider(split);
        } else {
          reasons.push_back(why);
        }
      }
    }
  } else {
    for (int o = 0; o < goals_.objectCount(); ++o) {
      if (!goals_.concerns(o) || !seen[static_cast<size_t>(o)] || goals_.inGoal(o, at) || exhausted(o)) continue;
      Vec2 goal;
      if (!goalOf(o, at, seen, aim_offsets[static_cast<size_t>(o)], goal)) {
        reasons.push_back(fmt::format("no free place left for object {}", scene_.objects[static_cast<size_t>(o)].id));
        continue;
      }
      Candidate push;
      std::string why;
      if (planPush(o, goal, droplet, at, seen, push, why)) {
        consider(push);
      } else {
        reasons.push_back(why);
      }
    }
  }
  // An object the task still has to place and has not given up (making room and splitting
  // clusters are for those only).
  const auto unfinished = [&](int o) {
    const std::size_t k = static_cast<size_t>(o);
    return goals_.concerns(o) && seen[k] && !goals_.inGoal(o, at) && attempts[k] < settings_.max_attempts;
  };
  // Nothing can be pushed as it is: make room for the first push that could follow.
  if (!found && goals_.task().kind != ManipulationKind::kSeparate) {
    for (int o = 0; o < goals_.objectCount(); ++o) {
      if (!unfinished(o)) continue;
      Vec2 goal;
      Candidate room;
      if (goalOf(o, at, seen, aim_offsets[static_cast<size_t>(o)], goal) &&
          planMakeRoom(o, goal, droplet, at, seen, attempts, room)) {
        consider(room);
      }
    }
  }
  // Still nothing: a cluster, where the place behind every object lies within a neighbour's
  // clearance and no neighbour can be pushed out of it (the sort of eight ended so, four objects
  // about 1 mm apart). Its tightest pair is split by the stretched droplet's tip, as a separation
  // is; the plans after it find room between them.
  if (!found && goals_.task().kind != ManipulationKind::kSeparate) {
    const Footprint tip =
        Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), settings_.sweep_sigma, rig_.droplet.footprint_radius_m);
    const double tip_width = 2.0 * tip.b;
    for (int i = 0; i < goals_.objectCount(); ++i) {
      for (int j = i + 1; j < goals_.objectCount() && unfinished(i); ++j) {
        const double gap = goals_.gap(i, j, at);
        if (!unfinished(j) || gap >= tip_width) continue;
        Candidate split;
        std::string why;
        // Inside a cluster a full sweep's tip runs into the next object: then only the front half
        // of the droplet goes in (its width there opens the gap to 0.87 of the droplet's).
        if (!planSplit(i, j, droplet, at, seen, settings_.sweep_overrun_m, split, why) &&
            !planSplit(i, j, droplet, at, seen, -tip.a / 2.0, split, why)) {
          reasons.push_back(why);
          continue;
        }
        split.cost = gap;
        split.steps.back().prepares = true;
        consider(split);
      }
    }
  }
  if (found) {
    plan.status = Plan::Status::kSteps;
    plan.steps = std::move(best.steps);
    return plan;
  }
  plan.status = Plan::Status::kStuck;
  for (const std::string& reason : reasons) plan.reason += (plan.reason.empty() ? "" : "; ") + reason;
  if (plan.reason.empty()) plan.reason = "nothing left that can be done";
  return plan;
}

}  // namespace ferro::tasks
