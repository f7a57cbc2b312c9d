// The overlay's drawing of the NMPC's plans: the ball's planned path is drawn where the plan
// has it (a dot at each node, the ball's outline at the horizon's end) and nowhere else.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "ferro/console/overlay.hpp"
#include "ferro/estimation/camera_model.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::console {
namespace {

class OverlayTest : public ::testing::Test {
 protected:
  OverlayTest() : camera(rig.camera), frame(rig.camera.height_px, rig.camera.width_px, CV_8UC3, cv::Scalar::all(0)) {
    reference.path.position = Vec2::Zero();
  }

  cv::Mat draw(PlanView ball_plan) {
    Overlay overlay(rig, 10, kLinePx);
    cv::Mat out;
    overlay.draw(frame, seen, reference, PlanView{}, ball_plan, 1.0, out);
    return out;
  }

  static constexpr int kLinePx = 2;
  Rig rig = loadRig("paper");
  estimation::CameraModel camera;
  cv::Mat frame;
  /// Nothing tracked: only the reference's cross (at the centre) and the time are drawn besides.
  estimation::Observation seen;
  control::ReferenceSample reference;
};

TEST_F(OverlayTest, TheBallsPlanIsDrawnAtItsNodesAndTheBallWhereThePlanEnds) {
  // A push along +x, 6 mm from the centre: the plan's 14 nodes over 0.8 mm.
  std::vector<Vec2> plan;
  for (int k = 0; k < 14; ++k) plan.push_back(Vec2(6e-3 + k * 0.8e-3 / 13, 4e-3));
  const cv::Mat without = draw(PlanView{});
  const cv::Mat with = draw(PlanView{plan.data(), plan.size()});

  const auto at = [](const cv::Mat& image, const Vec2& px) {
    return image.at<cv::Vec3b>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
  };
  for (const Vec2& node : plan) {
    const Vec2 px = camera.toPixel(node);
    EXPECT_EQ(at(without, px), cv::Vec3b(0, 0, 0));
    EXPECT_GT(cv::norm(at(with, px)), 200.0) << "no dot at the node " << px.transpose();
  }
  // The ball's outline where the plan ends, a ball's radius from its last node.
  const double radius_px = 0.5 * rig.ball.diameter_m / camera.metresPerPixel();
  const Vec2 end = camera.toPixel(plan.back());
  int outline = 0;
  for (int i = 0; i < 72; ++i) {
    const double a = i * 2.0 * M_PI / 72;
    outline += cv::norm(at(with, end + radius_px * Vec2(std::cos(a), std::sin(a)))) > 100.0 ? 1 : 0;
  }
  EXPECT_GT(outline, 20) << "no outline of the ball at the plan's end";

  // Everything the plan added lies within a ball's radius (and a line's width) of its nodes.
  cv::Mat changed;
  cv::compare(with.reshape(1), without.reshape(1), changed, cv::CMP_NE);
  changed = changed.reshape(3);
  int far = 0, added = 0;
  for (int y = 0; y < with.rows; ++y) {
    for (int x = 0; x < with.cols; ++x) {
      if (changed.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 0)) continue;
      ++added;
      double nearest = 1e9;
      for (const Vec2& node : plan) nearest = std::min(nearest, (camera.toPixel(node) - Vec2(x, y)).norm());
      far += nearest > radius_px + 2 * kLinePx ? 1 : 0;
    }
  }
  EXPECT_GT(added, 0);
  EXPECT_EQ(far, 0) << "the ball's plan drawn away from where it is";
}

}  // namespace
}  // namespace ferro::console
