// ShootingGrid: each interval's drag step is the exact one for its length, stages weigh by
// their length, and grids that cannot work are refused naming their owner.

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "ferro/mpc/shooting_grid.hpp"

namespace ferro::mpc {
namespace {

TEST(ShootingGrid, EachIntervalHasItsOwnExactDragStepAndTimeWeight) {
  const Rig rig = loadRig("paper");
  const ShootingGrid grid(rig, {0.02, 0.04, 0.06}, "test");
  ASSERT_EQ(grid.intervals(), 3);
  for (int k = 0; k < 3; ++k) {
    const DragStepCoefficients expected =
        dragStepCoefficients(rig.droplet.massKg(), rig.droplet.drag_n_s_per_m, grid.step(k));
    EXPECT_EQ(grid.drag(k).pv, expected.pv);
    EXPECT_EQ(grid.drag(k).vf, expected.vf);
  }
  EXPECT_DOUBLE_EQ(grid.intervalWeight(0), 1.0);
  EXPECT_DOUBLE_EQ(grid.intervalWeight(2), 3.0);
  EXPECT_DOUBLE_EQ(grid.nodeWeight(1), 1.0);  // node k closes interval k - 1
  EXPECT_DOUBLE_EQ(grid.nodeWeight(3), 3.0);
  EXPECT_EQ(grid.nodeOffset(0), 0.0);
  EXPECT_DOUBLE_EQ(grid.nodeOffset(2), 0.06);
  EXPECT_DOUBLE_EQ(grid.horizon(), 0.12);
}

TEST(ShootingGrid, AnEmptyGridOrANonPositiveIntervalIsRefusedNamingItsOwner) {
  const Rig rig = loadRig("paper");
  for (const std::vector<double>& steps : {std::vector<double>{}, std::vector<double>{0.02, 0.0}}) {
    try {
      ShootingGrid(rig, steps, "SomeProblem");
      FAIL() << "accepted " << steps.size() << " intervals";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("SomeProblem: ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace ferro::mpc
