// The console's tasks built against the run's rig (`OperatorTasks`): what the rig cannot do is
// refused with the field named — a σ at or beyond the rig's cap, a goal outside the usable dish —
// and what it can do becomes a controller.

#include "ferro/app/operator_tasks.hpp"

#include <string>

#include <gtest/gtest.h>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/controller_field_map.hpp"

namespace ferro::app {
namespace {

class OperatorTasksTest : public ::testing::Test {
 protected:
  OperatorTasksTest()
      : scenario_(loadScenario(std::string(FERRO_SOURCE_DIR) + "/scenarios/console-transport.yaml")),
        settings_(parseControllerSettings("{}", "defaults")),
        map_(makeControllerFieldMap(scenario_.rig)),
        tasks_(scenario_, settings_, "pid", *map_) {
    now_.cycle = 10;
    now_.t_s = 0.2;
    now_.estimate.droplet_position = Vec2(1e-3, 0.0);
  }

  static console::TaskRequest move(double sigma) {
    console::TaskRequest request;
    request.kind = console::TaskKind::kMove;
    request.to_m = Vec2(5e-3, 2e-3);
    request.deformation.mode = control::DeformationMode::kFixed;
    request.deformation.sigma = sigma;
    return request;
  }

  std::string refusal(const console::TaskRequest& request) {
    try {
      tasks_.build(request, now_);
    } catch (const console::TaskError& e) {
      return e.what();
    }
    return "";
  }

  Scenario scenario_;
  ControllerSettings settings_;
  std::unique_ptr<FieldMap> map_;
  OperatorTasks tasks_;
  console::LiveSnapshot now_;
};

TEST_F(OperatorTasksTest, ASigmaWithinTheRigsCapBuildsAController) {
  EXPECT_NE(tasks_.build(move(0.5 * (1.0 + scenario_.rig.deformation.sigma_max)), now_).controller, nullptr);
}

TEST_F(OperatorTasksTest, ASigmaAtTheRigsCapIsRefusedNamingTheField) {
  const std::string message = refusal(move(scenario_.rig.deformation.sigma_max));
  EXPECT_NE(message.find("deformation.sigma"), std::string::npos) << message;
  EXPECT_NE(message.find("sigma_max"), std::string::npos) << message;
}

TEST_F(OperatorTasksTest, AGoalOutsideTheUsableDishIsRefused) {
  console::TaskRequest request = move(1.5);
  request.to_m = Vec2(0.034, 0.0);
  const std::string message = refusal(request);
  EXPECT_NE(message.find("outside the usable dish"), std::string::npos) << message;
}

TEST_F(OperatorTasksTest, AGoalInTheDishWhereTheCameraWouldNotSeeTheDropletWholeIsRefused) {
  console::TaskRequest request = move(1.5);
  request.to_m = Vec2(0.0, 0.018);  // 18 mm up: the paper camera sees to 21 mm, the droplet reaches 5 mm
  const std::string message = refusal(request);
  EXPECT_NE(message.find("the camera's view"), std::string::npos) << message;
  request.to_m = Vec2(0.0, 0.015);
  EXPECT_NE(tasks_.build(request, now_).controller, nullptr);
}

}  // namespace
}  // namespace ferro::app
