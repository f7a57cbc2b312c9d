// Online adaptation in closed loop (issue 17): the NMPC on the paper's 0.2 rad/s circle, on the
// paper-profile plant, with a droplet whose force coefficient and drag are 40 % off the rig
// file's, with one that loses volume during the run, and with coils 20 % off their calibration.
// The tracking error from 10 s on (the axis's, for the coils) must be within 1.5x the matched
// plant's, and the gains the estimator hands the NMPC must follow the truth; without adaptation
// the same runs are worse than that.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/controller_settings.hpp"
#include "ferro/app/csv.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"

namespace ferro::app {
namespace {

constexpr double kFromS = 10.0;

struct Track {
  /// Position error rms from kFromS on [mm].
  double rms_mm = 0.0;
  /// The long axis's error rms after the settle time (summary.json) [°].
  double axis_rms_deg = 0.0;
  /// The handed mobility gain at kFromS and at the end.
  double mobility_at_from = 1.0;
  double mobility_at_end = 1.0;
  double drag_at_end = 1.0;
};

Track runCircle(const std::string& plant_keys, bool adaptation, const std::string& dir, bool coil_gains = true) {
  const std::string file = std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-tangential.yaml";
  std::string text = testing::readAll(file);
  if (!plant_keys.empty()) {
    text = testing::replaceOnce(text, "disabled_coils: []}", "disabled_coils: [], " + plant_keys + "}");
  }
  SimulationOptions options;
  options.controller = "nmpc";
  options.camera = false;
  options.settings.adaptation.enabled = adaptation;
  options.settings.adaptation.coil_gains.enabled = coil_gains;
  options.out_dir = testing::freshDir(dir).string();
  const nlohmann::json summary = runSimulation(parseScenario(text, file), options).summary;

  const std::vector<std::string> log = testing::lines(std::filesystem::path(options.out_dir) / "log.csv");
  const std::vector<std::string> header = splitCsvLine(log.at(0));
  Track track;
  double sum = 0.0;
  int rows = 0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    const testing::LogRow row{header, splitCsvLine(log[i])};
    if (std::stod(row["t_s"]) < kFromS) continue;
    if (rows == 0) track.mobility_at_from = std::stod(row["mobility_gain"]);
    const double dx = std::stod(row["droplet_x_mm"]) - std::stod(row["ref_x_mm"]);
    const double dy = std::stod(row["droplet_y_mm"]) - std::stod(row["ref_y_mm"]);
    sum += dx * dx + dy * dy;
    ++rows;
    track.mobility_at_end = std::stod(row["mobility_gain"]);
    track.drag_at_end = std::stod(row["drag_gain"]);
  }
  track.rms_mm = std::sqrt(sum / rows);
  track.axis_rms_deg = summary["angle_error_deg"]["rms"].get<double>();
  return track;
}

class AdaptationLoopTest : public ::testing::Test {
 protected:
  // Each test runs in a process of its own, two at a time: each its own matched run's folder.
  static void SetUpTestSuite() { matched_ = runCircle("", true, "adaptation_matched_" + std::to_string(::getpid())); }
  static Track matched_;
};
Track AdaptationLoopTest::matched_;

struct Mismatch {
  const char* name;
  /// plant keys; the paper profile's drag is 4e-4 N s/m, the rig's susceptibility 0.8
  /// (k ∝ χ / (1 + χ): 1.647 is 1.4 times its k, 0.3636 0.6 times).
  const char* plant_keys;
  double true_mobility;
};

class FortyPercentOffInClosedLoop : public AdaptationLoopTest, public ::testing::WithParamInterface<Mismatch> {};

TEST_P(FortyPercentOffInClosedLoop, TracksWithinOneAndAHalfTimesTheMatchedErrorFromTenSeconds) {
  const Mismatch m = GetParam();
  const Track adapted = runCircle(m.plant_keys, true, std::string("adaptation_") + m.name);
  const Track nominal = runCircle(m.plant_keys, false, std::string("adaptation_off_") + m.name);
  std::printf(
      "%s: rms from %.0f s %.3f mm adapted, %.3f mm without, %.3f mm matched; mobility x%.2f at %.0f s, "
      "x%.2f at the end (x%.2f matched), drag x%.2f\n",
      m.name, kFromS, adapted.rms_mm, nominal.rms_mm, matched_.rms_mm, adapted.mobility_at_from, kFromS,
      adapted.mobility_at_end, matched_.mobility_at_end, adapted.drag_at_end);
  EXPECT_LT(adapted.rms_mm, 1.5 * matched_.rms_mm);
  EXPECT_GT(nominal.rms_mm, 1.5 * matched_.rms_mm);
  // The plant has effects the model does not (saturation, drag anisotropy, the footprint), which
  // take the matched plant's learnt mobility 10 % off 1 at times: the gain is compared with it.
  for (const double gain : {adapted.mobility_at_from, adapted.mobility_at_end}) {
    EXPECT_NEAR(std::log(gain / matched_.mobility_at_end), std::log(m.true_mobility), std::log(1.25));
  }
}

INSTANTIATE_TEST_SUITE_P(
    AdaptationLoopTest, FortyPercentOffInClosedLoop,
    ::testing::Values(
        Mismatch{"more_mobile", "true_rig: {droplet: {drag_n_s_per_m: 2.4e-4, susceptibility: 1.647}}", 1.4 / 0.6},
        Mismatch{"less_mobile", "true_rig: {droplet: {drag_n_s_per_m: 5.6e-4, susceptibility: 0.3636}}", 0.6 / 1.4}),
    [](const ::testing::TestParamInfo<Mismatch>& param) { return std::string(param.param.name); });

TEST_F(AdaptationLoopTest, FollowsADropletLosingVolume) {
  // 1 % of its volume a second: at 34 s two thirds of it, which moves 0.66 as far for a pull.
  const Track adapted = runCircle("volume_change_per_s: -0.01", true, "adaptation_shrinking");
  const Track nominal = runCircle("volume_change_per_s: -0.01", false, "adaptation_off_shrinking");
  const double true_mobility_at_end = 1.0 - 0.01 * 34.0;
  std::printf(
      "shrinking: rms from %.0f s %.3f mm adapted, %.3f mm without, %.3f mm matched; mobility x%.2f at the "
      "end (true x%.2f)\n",
      kFromS, adapted.rms_mm, nominal.rms_mm, matched_.rms_mm, adapted.mobility_at_end, true_mobility_at_end);
  EXPECT_LT(adapted.rms_mm, 1.5 * matched_.rms_mm);
  EXPECT_LT(adapted.rms_mm, nominal.rms_mm);
  // The random walk the filter expects (3 %/sqrt(s)) follows a drift of 1 %/s a little late.
  EXPECT_NEAR(std::log(adapted.mobility_at_end / matched_.mobility_at_end), std::log(true_mobility_at_end),
              std::log(1.25));
}

TEST_F(AdaptationLoopTest, CoilsTwentyPercentOffTheirCalibrationKeepTheAxisOfTheMatchedPlant) {
  // The paper profile's plant already has coils 3 % off; here 20 %.
  const Track adapted = runCircle("calibration_error: 0.2", true, "adaptation_coils");
  const Track without = runCircle("calibration_error: 0.2", true, "adaptation_off_coils", false);
  std::printf(
      "coils 20 %% off: axis rms %.3f deg with the coil gains, %.3f deg without, %.3f deg matched; position "
      "%.3f / %.3f / %.3f mm\n",
      adapted.axis_rms_deg, without.axis_rms_deg, matched_.axis_rms_deg, adapted.rms_mm, without.rms_mm,
      matched_.rms_mm);
  EXPECT_LT(adapted.axis_rms_deg, 1.5 * matched_.axis_rms_deg);
  EXPECT_GT(without.axis_rms_deg, 3.0 * matched_.axis_rms_deg);
  EXPECT_LT(adapted.rms_mm, 1.5 * matched_.rms_mm);
}

}  // namespace
}  // namespace ferro::app
