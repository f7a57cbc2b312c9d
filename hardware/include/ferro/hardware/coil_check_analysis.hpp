#pragma once
// The arithmetic of the bring-up check (CoilCheck, docs/bring-up.md): how far a pulse moved the
// droplet, which coil it moved it towards, which pairs of coils show their relative polarity,
// and the polarities that explain what the pairs showed.
//
// What can be seen. The force on the ferrofluid is k (B·∇)B = (k/2) ∇|B|²: quadratic in the
// field. One coil alone pulls the droplet towards itself whatever the sign of its current, so a
// single pulse tells where a channel's coil is, never its polarity. Two coils a and b together
// give |B|² = |B_a|² + |B_b|² + 2 B_a·B_b: the cross term changes sign with the relative sign of
// their currents, so the motion with (+I, +I) minus the motion with (+I, −I) is
// 2 k I² ∇(b_a·b_b) for coils wired alike and the opposite for a pair in which one is reversed.
// Turning every current round leaves every force as it was: only polarities relative to one
// another exist, and only they matter to a controller.

#include <array>
#include <utility>
#include <vector>

#include "ferro/model/types.hpp"

namespace ferro::hardware {

/// A droplet position the tracker saw, at the time its frame was taken.
struct TimedPosition {
  double t_s = 0.0;
  Vec2 position = Vec2::Zero();
};

/// The droplet's path over a rest (coils off) as a straight line p(t) = at + rate (t - t_mid):
/// it stands still, or drifts with what moves it without the coils (convection, a tilt).
struct RestLine {
  /// Positions the line was fitted to; fewer than two: no line.
  int frames = 0;
  double t_mid_s = 0.0;
  Vec2 at = Vec2::Zero();
  Vec2 rate = Vec2::Zero();

  bool valid() const { return frames >= 2; }
  Vec2 positionAt(double t_s) const { return at + rate * (t_s - t_mid_s); }
};

/// Least-squares line through the positions with from_s <= t_s < to_s.
RestLine fitRestLine(const std::vector<TimedPosition>& seen, double from_s, double to_s);

/// What a pulse did to the droplet: the offset between the lines of the rests before and after
/// it, taken at the middle of the pulse, so that a steady drift cancels.
Vec2 pulseMotion(const RestLine& before, const RestLine& after, double pulse_mid_s);

/// The candidate whose direction is closest to `motion`'s (largest cosine); -1 when motion or
/// every candidate is zero. `cosine` is set to that largest cosine.
int closestDirection(const Vec2& motion, const std::array<Vec2, kNumCoils>& candidates, double& cosine);

/// The coil each channel drives: of the assignments that give every channel its own coil, the
/// one with the largest sum over the channels in `moved` of cosine[channel][coil] (the cosine
/// between the channel's motion and the coil's predicted pull). A cable drives one coil and a
/// coil hangs on one cable, so a channel whose motion was blurred by a disturbance is placed by
/// the others rather than on a coil that another channel plainly drives.
std::array<int, kNumCoils> assignCoils(const std::array<std::array<double, kNumCoils>, kNumCoils>& cosine,
                                       const std::array<bool, kNumCoils>& moved);

/// Up to `count` pairs of the channels in `usable` to test for relative polarity, strongest
/// first by `strength` (symmetric, per pair): first a maximum spanning tree (every usable
/// channel reached through the strongest pairs that join it), then the strongest of the other
/// pairs, which check the tree's verdicts.
std::vector<std::pair<int, int>> choosePairs(const std::array<std::array<double, kNumCoils>, kNumCoils>& strength,
                                             const std::array<bool, kNumCoils>& usable, int count);

/// The relative polarity a pair showed: +1 alike, -1 opposite, 0 not told.
struct PairVerdict {
  int a = 0;
  int b = 0;
  int relative = 0;
};

enum class Polarity {
  /// Not tested, or no pair told.
  kUnknown,
  kAsTheOthers,
  kInverted,
  /// Two groups of equal size: which of them is the reversed one cannot be told (a global
  /// change of sign changes no force).
  kAmbiguous,
};
const char* toString(Polarity polarity);

struct PolaritySolution {
  std::array<Polarity, kNumCoils> channel{};
  /// The verdicts contradict one another (a loop of pairs whose signs do not multiply to +1).
  bool consistent = true;
};

/// Signs s_c with s_a s_b = relative for every verdict that told, spread from the first channel
/// of each group the telling pairs join. In the largest group the majority is "as the others"
/// and the minority "inverted"; channels outside it cannot be compared with it and stay unknown.
PolaritySolution solvePolarity(const std::vector<PairVerdict>& verdicts);

}  // namespace ferro::hardware
