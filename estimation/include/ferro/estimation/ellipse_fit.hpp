#pragma once
// Direct least-squares ellipse fit (Fitzgibbon, Pilu & Fisher 1999) in the numerically stable
// form of Halir & Flusser (1998). The tracker uses it for a droplet cut off by the image border,
// whose moments would be those of the visible part only; the edge points that are in view still
// lie on the whole ellipse.

#include <cstddef>

#include "ferro/model/types.hpp"

namespace ferro::estimation {

struct Ellipse {
  Vec2 centre = Vec2::Zero();
  double semi_major = 0.0;
  double semi_minor = 0.0;
  /// Unit vector along the major axis (axial).
  Vec2 axis = Vec2::UnitX();
};

/// Fits an ellipse to `count` points; false when they do not determine one (fewer than six,
/// collinear, or best fitted by a hyperbola or parabola). Does not allocate.
bool fitEllipse(const Vec2* points, std::size_t count, Ellipse& ellipse);

}  // namespace ferro::estimation
