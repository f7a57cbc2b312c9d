// MaskedFieldMap: a coil taken out contributes nothing to the field or any of its derivatives,
// the other coils are untouched, and the force is the base map's with that coil's current zero.

#include <stdexcept>

#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/masked_field_map.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro {
namespace {

struct MaskedFieldMapTest : ::testing::Test {
  Rig rig = loadRig("paper");
  MonopoleFieldMap base = MonopoleFieldMap::fromRig(rig);
  MaskedFieldMap masked{base};
  Vec2 p{3e-3, -5e-3};
};

void expectColumns(const FieldMatrix& masked, const FieldMatrix& base, int dead) {
  for (int c = 0; c < kNumCoils; ++c) {
    if (c == dead) {
      EXPECT_EQ(masked.col(c), Vec2::Zero()) << "coil " << c;
    } else {
      EXPECT_EQ(masked.col(c), base.col(c)) << "coil " << c;
    }
  }
}

TEST_F(MaskedFieldMapTest, WithAllCoilsInUseItIsTheBaseMap) {
  FieldJet a, b;
  masked.evaluate(p, 3, a);
  base.evaluate(p, 3, b);
  expectColumns(a.b, b.b, -1);
  expectColumns(a.d3[2], b.d3[2], -1);
  EXPECT_EQ(masked.inUse(), Currents::Ones());
}

TEST_F(MaskedFieldMapTest, ADisabledCoilIsZeroInEveryOrder) {
  masked.disableCoil(2);
  FieldJet a, b;
  masked.evaluate(p, 3, a);
  base.evaluate(p, 3, b);
  expectColumns(a.b, b.b, 2);
  for (int i = 0; i < 2; ++i) expectColumns(a.d1[static_cast<size_t>(i)], b.d1[static_cast<size_t>(i)], 2);
  for (int i = 0; i < 3; ++i) expectColumns(a.d2[static_cast<size_t>(i)], b.d2[static_cast<size_t>(i)], 2);
  for (int i = 0; i < 4; ++i) expectColumns(a.d3[static_cast<size_t>(i)], b.d3[static_cast<size_t>(i)], 2);
  EXPECT_EQ(masked.inUse()[2], 0.0);
  EXPECT_EQ(masked.contains(p), base.contains(p));
}

TEST_F(MaskedFieldMapTest, TheForceIsTheBaseMapsWithThatCoilsCurrentZero) {
  masked.disableCoil(0);
  const double k = rig.droplet.forceCoefficient();
  Currents i;
  i << 1.7, -0.4, 2.1, -1.2, 0.6;
  Currents without = i;
  without[0] = 0.0;
  ActuationData a, b;
  Actuation(masked, k).evaluate(p, i, 1, a);
  Actuation(base, k).evaluate(p, without, 1, b);
  EXPECT_NEAR((a.force - b.force).norm(), 0.0, 1e-12 * b.force.norm());
  EXPECT_GT(b.force.norm(), 0.0);
}

TEST_F(MaskedFieldMapTest, ACoilIndexOutsideTheRigIsRefused) {
  EXPECT_THROW(masked.disableCoil(-1), std::out_of_range);
  EXPECT_THROW(masked.disableCoil(kNumCoils), std::out_of_range);
}

TEST_F(MaskedFieldMapTest, CoilGainsScaleTheirColumnsInEveryOrderAndADeadCoilStaysOut) {
  Currents gains;
  gains << 1.1, 0.9, 1.2, 0.8, 1.05;
  masked.setCoilGains(gains);
  masked.disableCoil(3);
  FieldJet a, b;
  masked.evaluate(p, 3, a);
  base.evaluate(p, 3, b);
  for (int c = 0; c < kNumCoils; ++c) {
    const double scale = c == 3 ? 0.0 : gains[c];
    EXPECT_EQ(a.b.col(c), (scale * b.b.col(c)).eval()) << c;
    EXPECT_EQ(a.d2[1].col(c), (scale * b.d2[1].col(c)).eval()) << c;
    EXPECT_EQ(a.d3[0].col(c), (scale * b.d3[0].col(c)).eval()) << c;
  }
  // The field of the gained map is the base map's with each current times its gain.
  Currents i;
  i << 1.0, -0.5, 0.3, 2.0, -1.2;
  EXPECT_TRUE((a.b * i).isApprox(b.b * gains.cwiseProduct(masked.inUse()).cwiseProduct(i)));
  masked.setCoilGains(Currents::Ones());
  masked.evaluate(p, 0, a);
  expectColumns(a.b, b.b, 3);
}

}  // namespace
}  // namespace ferro
