#pragma once
// The droplet's (or an object's) way from one point to another round everything else in the
// dish: the shortest path on a grid over the usable dish (and the part of it the camera sees,
// when one is given) whose cells keep the clearance asked
// from every body and from the rim, shortened to the few straight legs that stay as clear
// (each leg checked exactly against the bodies, not on the grid). The grid and its search
// buffers are sized once; a plan costs about a millisecond (bench/micro: BM_RoutePlanner).

#include <optional>
#include <vector>

#include "ferro/model/camera_view.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/model/types.hpp"

namespace ferro::tasks {

struct RoutePlannerSettings {
  /// Side of a grid cell [m]: fine enough to find a way through a gap a few cells wide.
  double cell_m = 0.5e-3;
};

class RoutePlanner {
 public:
  /// Plans inside the disc of `usable_radius_m` about the dish centre and, when given, inside
  /// `usable_view` (the centre of what moves must stay inside both). Throws
  /// std::invalid_argument for a radius or cell that is not positive, or a grid of more than a
  /// million cells.
  RoutePlanner(double usable_radius_m, const RoutePlannerSettings& settings,
               const std::optional<ViewRectangle>& usable_view = std::nullopt);

  /// A route from `from` to `to` that keeps at least `clearance_m` between a disc of `radius_m`
  /// and each body, and the disc's centre inside the usable dish, wherever it can: the points to
  /// pass, `from` first and `to` last. Where it cannot (the droplet squeezed between objects,
  /// or touching what it just pushed) it passes closer, at a cost that grows with how much
  /// closer, but never into a body unless it starts in one. `to` itself must keep the clearance.
  /// Empty when there is no route.
  std::optional<std::vector<Vec2>> plan(const Vec2& from, const Vec2& to, double radius_m, double clearance_m,
                                        const std::vector<Obstacle>& bodies);

  /// The gap between a disc of radius_m at p and the nearest body, or the usable area's edge
  /// (its centre's distance inside it), whichever is less.
  double clearanceAt(const Vec2& p, double radius_m, const std::vector<Obstacle>& bodies) const;
  /// The least clearance along the straight leg a-b (the edge's taken at the ends: the usable
  /// area is convex).
  double legClearance(const Vec2& a, const Vec2& b, double radius_m, const std::vector<Obstacle>& bodies) const;

 private:
  /// How far p lies inside the usable area (negative: outside).
  double insideDistance(const Vec2& p) const;
  int cellOf(const Vec2& p) const;
  Vec2 centreOf(int cell) const;

  double usable_radius_m_;
  std::optional<ViewRectangle> usable_view_;
  double cell_m_;
  int side_;
  std::vector<float> clearance_;
  std::vector<float> cost_;
  std::vector<int> parent_;
  std::vector<std::pair<float, int>> open_;
};

}  // namespace ferro::tasks
