// The bring-up check's arithmetic (coil_check_analysis.hpp): rest lines, a pulse's motion with a
// drift that cancels, the closest coil, the pairs to test and the polarities they imply.

#include <array>
#include <cmath>
#include <cstdlib>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/hardware/coil_check_analysis.hpp"
#include "ferro/model/actuation.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::hardware {
namespace {

TEST(CoilCheckAnalysisTest, ARestLineFitsADriftAndItsOffsetIsThePulsesMotion) {
  // Drifting at (1, -2) mm/s; a pulse between 1.0 and 1.5 s moves the droplet by (3, 1) mm.
  const Vec2 drift(1e-3, -2e-3);
  const Vec2 jump(3e-3, 1e-3);
  std::vector<TimedPosition> seen;
  for (int k = 0; k < 150; ++k) {
    const double t = 0.02 * k;
    Vec2 p = Vec2(0.01, 0.0) + drift * t;
    if (t >= 1.5) p += jump;
    if (t < 1.0 || t >= 1.5) seen.push_back({t, p});
  }
  const RestLine before = fitRestLine(seen, 0.4, 1.0);
  const RestLine after = fitRestLine(seen, 1.7, 2.3);
  EXPECT_EQ(before.frames, 30);
  EXPECT_NEAR((before.rate - drift).norm(), 0.0, 1e-12);
  const Vec2 motion = pulseMotion(before, after, 1.25);
  EXPECT_NEAR((motion - jump).norm(), 0.0, 1e-12);
  EXPECT_FALSE(fitRestLine(seen, 1.0, 1.5).valid());
}

TEST(CoilCheckAnalysisTest, TheClosestDirectionIsTheLargestCosine) {
  std::array<Vec2, kNumCoils> pulls;
  for (int c = 0; c < kNumCoils; ++c)
    pulls[static_cast<size_t>(c)] = Vec2(std::cos(1.2566 * c), std::sin(1.2566 * c)) * 1e-6;
  double cosine = 0.0;
  EXPECT_EQ(closestDirection(Vec2(-0.8, 0.55), pulls, cosine), 2);  // 145 deg: coil 3 at 144 deg
  EXPECT_GT(cosine, 0.99);
  EXPECT_EQ(closestDirection(Vec2::Zero(), pulls, cosine), -1);
}

TEST(CoilCheckAnalysisTest, EveryChannelGetsItsOwnCoilByTheBestSumOfCosines) {
  // Channel 3's blurred motion points slightly more to coil 2 than to coil 3, but channel 2
  // plainly drives coil 2: channel 3 gets coil 3.
  std::array<std::array<double, kNumCoils>, kNumCoils> cosine{};
  for (auto& row : cosine) row.fill(-0.5);
  cosine[0][0] = 0.99;
  cosine[1][1] = 0.98;
  cosine[2][1] = 0.86;
  cosine[2][2] = 0.84;
  cosine[3][4] = 0.97;  // channels 4 and 5 swapped
  cosine[4][3] = 0.95;
  std::array<bool, kNumCoils> moved{};
  moved.fill(true);
  EXPECT_EQ(assignCoils(cosine, moved), (std::array<int, kNumCoils>{0, 1, 2, 4, 3}));
  // A channel that did not move takes the coil that is left.
  moved[2] = false;
  cosine[2].fill(0.0);
  EXPECT_EQ(assignCoils(cosine, moved)[2], 2);
}

TEST(CoilCheckAnalysisTest, ThePaperRigsCrossTermShowsInCoilsTwoApartAndHardlyInNeighbours) {
  // The numbers the pairs are chosen by (docs/bring-up.md): at the centre the motion with equal
  // minus opposite signs is 2.12 times a single coil's pull for coils two apart, 0.12 for
  // neighbours; a coil alone pulls the same whatever the sign of its current.
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  ActuationData data;
  const auto force = [&](const Currents& i) {
    actuation.evaluate(Vec2::Zero(), i, 0, data);
    return data.force;
  };
  Currents one = Currents::Zero();
  one(0) = 1.0;
  const double single = force(one).norm();
  EXPECT_NEAR((force(-one) - force(one)).norm(), 0.0, 1e-12 * single);
  for (const auto& [other, ratio] : {std::pair<int, double>{1, 0.12}, {2, 2.12}, {3, 2.12}, {4, 0.12}}) {
    Currents alike = one;
    alike(other) = 1.0;
    Currents opposite = one;
    opposite(other) = -1.0;
    EXPECT_NEAR((force(alike) - force(opposite)).norm() / single, ratio, 0.01) << "coils 1 and " << other + 1;
  }
}

TEST(CoilCheckAnalysisTest, PairsFormASpanningTreeOfTheStrongestThenTheNextStrongest) {
  // The paper rig at its centre: opposite coils (two apart) show their cross term, neighbours
  // hardly (2.12 vs 0.12 of a single coil's pull).
  std::array<std::array<double, kNumCoils>, kNumCoils> strength{};
  for (int a = 0; a < kNumCoils; ++a) {
    for (int b = 0; b < kNumCoils; ++b) {
      const int apart = std::abs(a - b);
      strength[static_cast<size_t>(a)][static_cast<size_t>(b)] = apart == 0                   ? 0.0
                                                                 : (apart == 1 || apart == 4) ? 0.12
                                                                                              : 2.12;
    }
  }
  std::array<bool, kNumCoils> all{};
  all.fill(true);
  const auto pairs = choosePairs(strength, all, 5);
  ASSERT_EQ(pairs.size(), 5u);
  for (const auto& [a, b] : pairs) {
    const int apart = std::abs(a - b);
    EXPECT_TRUE(apart == 2 || apart == 3) << a << "+" << b;
  }
  // Without channel 3 (unplaced) its pairs are not tested.
  std::array<bool, kNumCoils> some = all;
  some[2] = false;
  for (const auto& [a, b] : choosePairs(strength, some, 5)) EXPECT_TRUE(a != 2 && b != 2);
}

TEST(CoilCheckAnalysisTest, PolaritiesComeFromThePairsAndTheMinorityIsInverted) {
  // The pentagram 1-3-5-2-4-1 with channel 4 reversed: its two pairs show "opposite".
  const std::vector<PairVerdict> verdicts = {{0, 2, 1}, {2, 4, 1}, {4, 1, 1}, {1, 3, -1}, {3, 0, -1}};
  const PolaritySolution s = solvePolarity(verdicts);
  EXPECT_TRUE(s.consistent);
  for (int c = 0; c < kNumCoils; ++c) {
    EXPECT_EQ(s.channel[static_cast<size_t>(c)], c == 3 ? Polarity::kInverted : Polarity::kAsTheOthers) << c;
  }
  // The same with channel 1 (the start of the search) reversed.
  const PolaritySolution first = solvePolarity({{0, 2, -1}, {2, 4, 1}, {4, 1, 1}, {1, 3, 1}, {3, 0, -1}});
  EXPECT_EQ(first.channel[0], Polarity::kInverted);
  EXPECT_EQ(first.channel[2], Polarity::kAsTheOthers);
  // A loop whose signs do not multiply to +1 cannot be.
  EXPECT_FALSE(solvePolarity({{0, 2, 1}, {2, 4, 1}, {4, 1, 1}, {1, 3, 1}, {3, 0, -1}}).consistent);
  // A pair that told nothing leaves its channel unknown; channels apart from the largest group
  // cannot be compared with it; one against one is ambiguous.
  const PolaritySolution partial = solvePolarity({{0, 1, -1}, {0, 2, -1}, {3, 4, 1}, {1, 4, 0}});
  EXPECT_EQ(partial.channel[0], Polarity::kInverted);
  EXPECT_EQ(partial.channel[1], Polarity::kAsTheOthers);
  EXPECT_EQ(partial.channel[3], Polarity::kUnknown);
  EXPECT_EQ(partial.channel[4], Polarity::kUnknown);
  EXPECT_EQ(solvePolarity({{0, 1, -1}}).channel[1], Polarity::kAmbiguous);
  // Without a pair that told, nothing is known.
  for (const std::vector<PairVerdict>& none : {std::vector<PairVerdict>{}, std::vector<PairVerdict>{{0, 1, 0}}}) {
    const PolaritySolution unknown = solvePolarity(none);
    for (Polarity p : unknown.channel) EXPECT_EQ(p, Polarity::kUnknown);
  }
}

}  // namespace
}  // namespace ferro::hardware
