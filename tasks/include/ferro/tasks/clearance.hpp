#pragma once
// How far a body moving along a straight line passes from the others, in the obstacles' one
// shape (Obstacle: the points within a radius of a segment; an object is a disc, from == to).
// The route and push planners keep their paths clear with it, and their tests check them with it.

#include <vector>

#include "ferro/model/scene.hpp"
#include "ferro/model/types.hpp"

namespace ferro::tasks {

/// Shortest distance between the segments a0-a1 and b0-b1 (either may be a point).
double segmentDistance(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1);

/// The gap between the surfaces of a disc of `radius_m` whose centre moves from a to b and the
/// body, at their nearest: negative when they overlap somewhere along the way.
double sweptGap(const Vec2& a, const Vec2& b, double radius_m, const Obstacle& body);

/// The disc of radius r at p as a body.
Obstacle discBody(const Vec2& p, double radius_m);

/// The smallest sweptGap() to any of the bodies (+infinity for none).
double sweptGap(const Vec2& a, const Vec2& b, double radius_m, const std::vector<Obstacle>& bodies);

}  // namespace ferro::tasks
