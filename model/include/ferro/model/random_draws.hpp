#pragma once
// Random draws in a fixed order. The order in which a call's arguments are evaluated is
// unspecified: GCC evaluates Vec2(n(rng), n(rng)) right to left (y drawn first), clang left to
// right, so a simulated run written that way is not the same run when another compiler built it.
// Every draw of several numbers is sequenced here instead, in GCC's order (the last coordinate
// first): the runs measured and documented so far were GCC's, and stay what they were.

#include "ferro/model/types.hpp"

namespace ferro {

/// A point of two draws of `draw()`: y first, then x.
template <class Draw>
Vec2 drawVec2(Draw&& draw) {
  const double y = draw();
  const double x = draw();
  return Vec2(x, y);
}

}  // namespace ferro
