// The bring-up check (hardware::CoilCheck) on the simulated rig, through the rendered camera and
// the tracker: a rig wired as its file says passes; two swapped coils and a reversed one are
// found and named, over several seeds and from off the centre; a coil with an open winding is
// found dead. Physics the check relies on is the plant's, not the check's own model.

#include <string>

#include <gtest/gtest.h>

#include "ferro/estimation/estimator.hpp"
#include "ferro/hardware/coil_check.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/sim/sim_rig.hpp"

namespace ferro::sim {
namespace {

using hardware::CoilCheckReport;
using hardware::Polarity;

struct Checked {
  hardware::RigLoopResult result;
  CoilCheckReport report;
  std::string text;
};

Checked runCheck(const PlantSettings& plant, const Vec2& start = Vec2::Zero()) {
  const Rig rig = loadRig("paper");
  PlantState initial;
  initial.droplet_position = start;
  SimRigSettings sim_settings;
  sim_settings.camera_noise_m = 0.02e-3;
  SimRig sim(rig, plant, initial, sim_settings);
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  hardware::CoilCheck check(rig, map, hardware::CoilCheckSettings{});
  estimation::Estimator estimator(rig, map);
  hardware::RigLoopSettings loop_settings;
  loop_settings.observation_delay_cycles = 1;
  loop_settings.workspace_radius_m = 0.03;
  hardware::RigLoop loop(rig, hardware::RigParts{sim, sim.source(), sim.driver(), &sim.state()}, estimator, check,
                         loop_settings);
  Checked out;
  out.result = loop.run(check.cycles(), check, nullptr);
  out.report = check.report();
  out.text = out.report.describe(rig);
  EXPECT_TRUE(sim.driver().safe());
  return out;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(CoilCheckTest, ARigWiredAsItsFileSaysPasses) {
  const Checked c = runCheck(PlantSettings{});
  ASSERT_EQ(c.result.reason, hardware::StopReason::kCompleted) << c.result.message;
  EXPECT_TRUE(c.report.complete);
  EXPECT_TRUE(c.report.passed()) << c.text;
  for (int ch = 0; ch < kNumCoils; ++ch) {
    const auto& f = c.report.channels[static_cast<size_t>(ch)];
    EXPECT_EQ(f.coil, ch) << c.text;
    EXPECT_GT(f.motion_m, 0.5e-3) << c.text;
    EXPECT_GT(f.cosine, 0.95) << c.text;
  }
  ASSERT_EQ(c.report.pairs.size(), 5u);
  for (const auto& p : c.report.pairs) EXPECT_EQ(p.relative, 1) << c.text;
  EXPECT_TRUE(contains(c.text, "check passed")) << c.text;
}

TEST(CoilCheckTest, TwoSwappedCoilsAndAReversedOneAreFoundOverSeeds) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    PlantSettings plant;
    plant.seed = seed;
    plant.swapped_coils = {{1, 2}};  // coils 2 and 3
    plant.inverted_coils = {3};      // coil 4
    const Checked c = runCheck(plant);
    ASSERT_EQ(c.result.reason, hardware::StopReason::kCompleted) << c.result.message;
    EXPECT_FALSE(c.report.passed());
    const std::array<int, kNumCoils> expected = {0, 2, 1, 3, 4};
    for (int ch = 0; ch < kNumCoils; ++ch) {
      EXPECT_EQ(c.report.channels[static_cast<size_t>(ch)].coil, expected[static_cast<size_t>(ch)])
          << "seed " << seed << "\n"
          << c.text;
      EXPECT_EQ(c.report.channels[static_cast<size_t>(ch)].polarity,
                ch == 3 ? Polarity::kInverted : Polarity::kAsTheOthers)
          << "seed " << seed << "\n"
          << c.text;
    }
    EXPECT_TRUE(c.report.polarity_consistent) << c.text;
    EXPECT_TRUE(contains(c.text, "channels 2 and 3 drive each other's coils")) << c.text;
    EXPECT_TRUE(contains(c.text, "the coil on channel 4 (coil 4 (216 deg)) is wired the other way round")) << c.text;
    EXPECT_TRUE(contains(c.text, "check failed")) << c.text;
  }
}

TEST(CoilCheckTest, AReversedCoilInASwappedPairIsFoundFromOffTheCentre) {
  PlantSettings plant;
  plant.swapped_coils = {{0, 4}};  // coils 1 and 5
  plant.inverted_coils = {0};      // coil 1, now on channel 5
  const Checked c = runCheck(plant, Vec2(6e-3, -4e-3));
  ASSERT_EQ(c.result.reason, hardware::StopReason::kCompleted) << c.result.message;
  EXPECT_EQ(c.report.channels[0].coil, 4) << c.text;
  EXPECT_EQ(c.report.channels[4].coil, 0) << c.text;
  for (int ch = 0; ch < kNumCoils; ++ch) {
    EXPECT_EQ(c.report.channels[static_cast<size_t>(ch)].polarity,
              ch == 4 ? Polarity::kInverted : Polarity::kAsTheOthers)
        << c.text;
  }
}

// On the paper profile's floor the contact line pins the droplet until the pull passes a
// threshold: pulses of a fixed strength, weak enough for the coil that pulls hardest, left it
// where it was for the others (every seed failed). Ramped pulses that end once it has moved find
// each coil's, swapped and reversed coils included, and the droplet stays near where it was.
TEST(CoilCheckTest, OnAFloorThatPinsTheDropletRampedPulsesFindEveryCoil) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    PlantSettings plant = paperPlantSettings();
    plant.seed = seed;
    const Checked right = runCheck(plant);
    ASSERT_EQ(right.result.reason, hardware::StopReason::kCompleted) << right.result.message;
    EXPECT_TRUE(right.report.passed()) << right.text;
    for (const auto& f : right.report.channels)
      EXPECT_LT(f.motion_m, 4.0 * hardware::CoilCheckSettings{}.target_motion_m);
    plant.swapped_coils = {{1, 2}};
    plant.inverted_coils = {3};
    const Checked wrong = runCheck(plant);
    ASSERT_EQ(wrong.result.reason, hardware::StopReason::kCompleted) << wrong.result.message;
    const std::array<int, kNumCoils> expected = {0, 2, 1, 3, 4};
    for (int ch = 0; ch < kNumCoils; ++ch) {
      EXPECT_EQ(wrong.report.channels[static_cast<size_t>(ch)].coil, expected[static_cast<size_t>(ch)]) << wrong.text;
      EXPECT_EQ(wrong.report.channels[static_cast<size_t>(ch)].polarity,
                ch == 3 ? Polarity::kInverted : Polarity::kAsTheOthers)
          << wrong.text;
    }
  }
}

TEST(CoilCheckTest, ACoilThatCarriesNoCurrentIsFoundDeadAndFailsTheCheck) {
  PlantSettings plant;
  plant.disabled_coils = {2};
  const Checked c = runCheck(plant);
  EXPECT_EQ(c.result.reason, hardware::StopReason::kCompleted) << c.result.message;
  EXPECT_TRUE(c.report.channels[2].dead) << c.text;
  EXPECT_EQ(c.report.channels[2].coil, -1);
  EXPECT_FALSE(c.report.passed());
  EXPECT_TRUE(contains(c.text, "channel 3: measures no current")) << c.text;
}

TEST(CoilCheckTest, SettingsThatCannotWorkAreRefused) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  hardware::CoilCheckSettings s;
  s.current_a = 2.6;
  EXPECT_THROW(hardware::CoilCheck(rig, map, s), std::invalid_argument);
  s = hardware::CoilCheckSettings{};
  s.settle_s = s.rest_s;
  EXPECT_THROW(hardware::CoilCheck(rig, map, s), std::invalid_argument);
}

}  // namespace
}  // namespace ferro::sim
