#include "ferro/model/random_draws.hpp"

#include <gtest/gtest.h>

#include <random>

namespace ferro {
namespace {

TEST(RandomDrawsTest, APointDrawsItsYFirstWhicheverCompilerBuiltIt) {
  int calls = 0;
  const Vec2 p = drawVec2([&] { return static_cast<double>(++calls); });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(p, Vec2(2.0, 1.0));
}

TEST(RandomDrawsTest, TheSameSeedGivesTheSamePointsAsTwoSequencedDraws) {
  std::mt19937_64 a(5), b(5);
  std::normal_distribution<double> na(0.0, 1.0), nb(0.0, 1.0);
  for (int i = 0; i < 10; ++i) {
    const double y = nb(b);
    const double x = nb(b);
    EXPECT_EQ(drawVec2([&] { return na(a); }), Vec2(x, y));
  }
}

}  // namespace
}  // namespace ferro
