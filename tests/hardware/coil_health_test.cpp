// CoilHealth: a coil commanded a clear current that measures none for dead_after_s is found
// dead, once; small commands tell nothing; a short dip (a reversal, the coils' lag) is not a
// dead coil; settings that cannot work are refused.

#include <stdexcept>

#include <gtest/gtest.h>

#include "ferro/hardware/coil_health.hpp"

namespace ferro::hardware {
namespace {

constexpr double kCycle = 0.02;

TEST(CoilHealth, ACoilThatMeasuresNothingIsFoundDeadOnceAfterTheSetTime) {
  CoilHealth health(CoilHealthSettings{});
  Currents commanded;
  commanded << 1.0, -0.8, 0.6, 1.5, -2.0;
  Currents measured = commanded;
  measured[3] = 0.0;
  int found = 0;
  double found_at = -1.0;
  for (int k = 0; k <= 20; ++k) {
    const auto& now = health.update(commanded, measured, k * kCycle);
    for (int c = 0; c < kNumCoils; ++c) {
      if (now[static_cast<size_t>(c)]) {
        ++found;
        found_at = k * kCycle;
        EXPECT_EQ(c, 3);
      }
    }
  }
  EXPECT_EQ(found, 1);
  EXPECT_NEAR(found_at, CoilHealthSettings{}.dead_after_s, 1e-12);
  EXPECT_TRUE(health.dead(3));
  EXPECT_DOUBLE_EQ(health.deadSince(3), found_at);
  for (int c : {0, 1, 2, 4}) {
    EXPECT_FALSE(health.dead(c));
    EXPECT_LT(health.deadSince(c), 0.0);
  }
}

TEST(CoilHealth, SmallCommandsTellNothing) {
  CoilHealth health(CoilHealthSettings{});
  const Currents commanded = Currents::Constant(0.5 * CoilHealthSettings{}.min_command_a);
  for (int k = 0; k < 100; ++k) health.update(commanded, Currents::Zero(), k * kCycle);
  for (int c = 0; c < kNumCoils; ++c) EXPECT_FALSE(health.dead(c));
}

TEST(CoilHealth, AShortDipIsNotADeadCoil) {
  CoilHealthSettings settings;
  CoilHealth health(settings);
  const Currents commanded = Currents::Constant(1.0);
  const int dip = static_cast<int>(settings.dead_after_s / kCycle) - 2;
  for (int round = 0; round < 5; ++round) {
    for (int k = 0; k < dip; ++k) health.update(commanded, Currents::Zero(), (round * 100 + k) * kCycle);
    health.update(commanded, commanded, (round * 100 + dip) * kCycle);
  }
  for (int c = 0; c < kNumCoils; ++c) EXPECT_FALSE(health.dead(c));
  // A small command in between does not end a streak: it tells nothing either way.
  for (int k = 0; k <= dip + 4; ++k) {
    const Currents c = k % 2 == 0 ? commanded : Currents::Constant(0.05);
    health.update(c, Currents::Zero(), (1000 + k) * kCycle);
  }
  EXPECT_TRUE(health.dead(0));
}

TEST(CoilHealth, SettingsThatCannotWorkAreRefused) {
  CoilHealthSettings s;
  s.min_command_a = 0.0;
  EXPECT_THROW(CoilHealth{s}, std::invalid_argument);
  s = CoilHealthSettings{};
  s.max_measured_fraction = 1.0;
  EXPECT_THROW(CoilHealth{s}, std::invalid_argument);
  s = CoilHealthSettings{};
  s.dead_after_s = -1.0;
  EXPECT_THROW(CoilHealth{s}, std::invalid_argument);
}

}  // namespace
}  // namespace ferro::hardware
