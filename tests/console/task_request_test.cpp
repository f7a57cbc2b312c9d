// The operator's task requests: every form the API takes, and a clear refusal naming the field
// for everything else.

#include <gtest/gtest.h>

#include "ferro/console/task_request.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::console {
namespace {

using nlohmann::json;

class TaskRequestTest : public ::testing::Test {
 protected:
  Rig rig = loadRig("paper");
  estimation::CameraModel camera{rig.camera};

  std::string refusal(const json& body) {
    try {
      parseTaskRequest(body, camera);
    } catch (const TaskError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(TaskRequestTest, ATransportInMillimetresOrInPixels) {
  const TaskRequest mm = parseTaskRequest({{"kind", "transport"}, {"ball", 0}, {"to_mm", {5.0, -2.0}}}, camera);
  EXPECT_EQ(mm.kind, TaskKind::kTransport);
  EXPECT_EQ(mm.ball, 0);
  EXPECT_NEAR(mm.to_m.x(), 5e-3, 1e-12);
  EXPECT_NEAR(mm.to_m.y(), -2e-3, 1e-12);
  const Vec2 px = camera.toPixel(Vec2(5e-3, -2e-3));
  const TaskRequest image = parseTaskRequest({{"kind", "transport"}, {"to_px", {px.x(), px.y()}}}, camera);
  EXPECT_NEAR((image.to_m - mm.to_m).norm(), 0.0, 1e-9);
}

TEST_F(TaskRequestTest, AMoveWithADeformationAndATrackOfDrawnPoints) {
  const TaskRequest move = parseTaskRequest({{"kind", "move"},
                                             {"to_mm", {1, 2}},
                                             {"speed_mm_s", 3},
                                             {"deformation", {{"mode", "fixed"}, {"sigma", 1.8}, {"angle_deg", 90}}}},
                                            camera);
  EXPECT_EQ(move.kind, TaskKind::kMove);
  EXPECT_NEAR(move.speed_m_s, 3e-3, 1e-12);
  EXPECT_EQ(move.deformation.mode, control::DeformationMode::kFixed);
  EXPECT_NEAR(move.deformation.sigma, 1.8, 1e-12);
  EXPECT_NEAR(move.deformation.angle_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(move.deformation.tolerance_rad, 5.0 * M_PI / 180.0, 1e-12);  // a scenario's default
  const TaskRequest track =
      parseTaskRequest({{"kind", "track"}, {"points_mm", {{0, 0}, {5, 0}, {5, 5}}}, {"closed", true}}, camera);
  EXPECT_EQ(track.kind, TaskKind::kTrack);
  ASSERT_EQ(track.points_m.size(), 3u);
  EXPECT_TRUE(track.closed);
  EXPECT_EQ(parseTaskRequest({{"kind", "hold"}}, camera).kind, TaskKind::kHold);
  const TaskRequest tight = parseTaskRequest(
      {{"kind", "move"}, {"to_mm", {1, 2}}, {"deformation", {{"mode", "fixed"}, {"tolerance_deg", 2}}}}, camera);
  EXPECT_NEAR(tight.deformation.tolerance_rad, 2.0 * M_PI / 180.0, 1e-12);
}

TEST_F(TaskRequestTest, TheScenarioFilesFormIsPassedOnWhole) {
  const json task = {{"kind", "track"},
                     {"path", {{"kind", "line"}, {"from_mm", {0, 0}}, {"to_mm", {5, 0}}, {"speed_mm_s", 1}}}};
  const TaskRequest r = parseTaskRequest(task, camera);
  EXPECT_EQ(r.kind, TaskKind::kScenario);
  EXPECT_EQ(r.scenario_task, task);
}

TEST_F(TaskRequestTest, EveryBadFieldIsNamed) {
  EXPECT_NE(refusal(json::array()).find("a JSON object"), std::string::npos);
  EXPECT_NE(refusal({{"kind", "teleport"}}).find("kind: expected one of transport, move, track, hold (got 'teleport')"),
            std::string::npos);
  EXPECT_NE(refusal({{"to_mm", {1, 2}}}).find("kind"), std::string::npos);
  EXPECT_NE(refusal({{"kind", "transport"}}).find("to_mm: expected one of to_mm and to_px"), std::string::npos);
  EXPECT_NE(refusal({{"kind", "transport"}, {"to_mm", {1, 2}}, {"to_px", {1, 2}}}).find("one of"), std::string::npos);
  EXPECT_NE(refusal({{"kind", "transport"}, {"to_mm", {1}}}).find("to_mm: expected [x, y]"), std::string::npos);
  EXPECT_NE(refusal({{"kind", "transport"}, {"to_mm", {1, "a"}}}).find("to_mm[1]: expected a number"),
            std::string::npos);
  EXPECT_NE(refusal({{"kind", "transport"}, {"ball", 0.5}, {"to_mm", {1, 2}}}).find("ball: expected a whole number"),
            std::string::npos);
  EXPECT_NE(refusal({{"kind", "move"}, {"to_mm", {1, 2}}, {"speed_mm_s", 0}}).find("speed_mm_s"), std::string::npos);
  EXPECT_NE(
      refusal({{"kind", "move"}, {"to_mm", {1, 2}}, {"deformation", {{"mode", "twist"}}}}).find("deformation.mode"),
      std::string::npos);
  EXPECT_NE(refusal({{"kind", "move"}, {"to_mm", {1, 2}}, {"deformation", {{"mode", "radial"}, {"sigma", 9}}}})
                .find("deformation.sigma"),
            std::string::npos);
  EXPECT_NE(refusal({{"kind", "move"}, {"to_mm", {1, 2}}, {"deformation", {{"mode", "radial"}, {"tolerance_deg", 90}}}})
                .find("deformation.tolerance_deg"),
            std::string::npos);
  EXPECT_NE(refusal({{"kind", "hold"}, {"to_mm", {1, 2}}}).find("to_mm: expected not this key"), std::string::npos);
  json many = json::array();
  for (std::size_t i = 0; i <= kMaxTaskPoints; ++i) many.push_back({0, 0});
  EXPECT_NE(refusal({{"kind", "track"}, {"points_mm", many}}).find("points_mm: expected a list of 1 to 64"),
            std::string::npos);
  EXPECT_NE(refusal({{"kind", "move"}, {"to_mm", {1e300, 0}}}).find("to_mm[0]"), std::string::npos);
}

}  // namespace
}  // namespace ferro::console
