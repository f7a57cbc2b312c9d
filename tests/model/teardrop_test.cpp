// The teardrop: a droplet pulled by a field gradient narrows towards the pull. Its outline keeps
// the footprint's area and puts the area centroid at the droplet's position; the plant points
// it at a single pulling coil.

#include <cmath>

#include <gtest/gtest.h>

#include "ferro/model/plant.hpp"

namespace ferro {
namespace {

constexpr double kR0 = 2.5e-3;

/// Area, centroid and the widths across the taper at +-x of an outline, on a fine grid.
struct Measured {
  double area = 0.0;
  Vec2 centroid = Vec2::Zero();
};

Measured measure(const TeardropOutline& outline) {
  const double h = 2e-5;
  Measured m;
  for (double x = -8e-3; x <= 8e-3; x += h) {
    for (double y = -8e-3; y <= 8e-3; y += h) {
      if (!outline.contains(Vec2(x, y))) continue;
      m.area += h * h;
      m.centroid += h * h * Vec2(x, y);
    }
  }
  m.centroid /= m.area;
  return m;
}

/// The outline's extent across `along` at the distance s from its centroid along it.
double widthAt(const TeardropOutline& outline, const Vec2& centroid, const Vec2& along, double s) {
  const Vec2 across(-along.y(), along.x());
  double width = 0.0;
  for (double t = -8e-3; t <= 8e-3; t += 1e-5)
    width += outline.contains(centroid + s * along + t * across) ? 1e-5 : 0.0;
  return width;
}

TEST(Teardrop, WithoutTaperItIsTheEllipse) {
  const Footprint f = Footprint::fromSigma(Vec2(1e-3, -2e-3), Vec2(std::cos(0.4), std::sin(0.4)), 2.0, kR0);
  const TeardropOutline outline = teardropOutline(f, Vec2::Zero(), kR0);
  EXPECT_EQ(outline.ellipse.center, f.center);
  EXPECT_TRUE(outline.contains(f.center + 0.99 * f.a * f.axis));
  EXPECT_FALSE(outline.contains(f.center + 1.01 * f.a * f.axis));
}

TEST(Teardrop, KeepsTheAreaAndTheCentroidAndNarrowsTowardsThePull) {
  const Vec2 centre(2e-3, 1e-3);
  const Footprint f = Footprint::fromSigma(centre, Vec2(std::cos(0.3), std::sin(0.3)), 2.0, kR0);
  // A taper not along the long axis: the centroid shift has a part across it too.
  const Vec2 pull(std::cos(0.8), std::sin(0.8));
  const TeardropOutline outline = teardropOutline(f, 0.25 * pull, kR0);
  const Measured m = measure(outline);
  EXPECT_NEAR(m.area, M_PI * f.a * f.b, 2e-3 * M_PI * f.a * f.b);
  EXPECT_NEAR((m.centroid - centre).norm(), 0.0, 2e-5);
  EXPECT_LT(widthAt(outline, m.centroid, pull, 1.5e-3), 0.85 * widthAt(outline, m.centroid, pull, -1.5e-3));
}

TEST(Teardrop, ThePlantPointsItAtASinglePullingCoil) {
  const Rig rig = loadRig("paper");
  PlantSettings s;
  s.disturbance_force_n = 0.0;
  s.taper_gain = 1.0;
  for (int c = 0; c < kNumCoils; ++c) {
    PlantState start;
    start.droplet_position = Vec2(2e-3, -1e-3);
    Plant plant(rig, s, start);
    Currents currents = Currents::Zero();
    currents[c] = 1.5;
    for (int k = 0; k < 10; ++k) plant.step(currents, rig.cycle_s);
    const Vec2 towards_coil =
        (rig.coils.source_distance_m * Vec2(std::cos(rig.coils.angle_rad[static_cast<std::size_t>(c)]),
                                            std::sin(rig.coils.angle_rad[static_cast<std::size_t>(c)])) -
         plant.state().droplet_position)
            .normalized();
    const Vec2& taper = plant.state().droplet_taper;
    EXPECT_GT(taper.norm(), 0.02) << "coil " << c + 1;
    EXPECT_GT(taper.normalized().dot(towards_coil), 0.999) << "coil " << c + 1;
  }
  // Without a field the droplet rounds and its taper relaxes away; with the knob off there is none.
  PlantState start;
  start.droplet_taper = Vec2(0.1, 0.0);
  Plant relaxing(rig, s, start);
  relaxing.step(Currents::Zero(), 1.0);
  EXPECT_LT(relaxing.state().droplet_taper.norm(), 1e-6);
  start.droplet_taper = Vec2::Zero();
  s.taper_gain = 0.0;
  Plant off(rig, s, start);
  off.step(Currents::Constant(1.0), 0.2);
  EXPECT_EQ(off.state().droplet_taper, Vec2::Zero());
}

}  // namespace
}  // namespace ferro
