// The tracker with many objects (issue 15) against the renderer's truth: every object found and
// identified by colour and size, identities kept while objects touch each other or the droplet
// and through a short occlusion, and the accuracy per object.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/estimation/tracker.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/sim/sim_camera.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro::sim {
namespace {

using estimation::Observation;
using estimation::Tracker;

constexpr double kMm = 1e-3;

SceneObject object(const Rig& rig, const std::string& id, ObjectShape shape, ObjectColour colour, double diameter_mm) {
  SceneObject o = sizedObject(rig, shape, diameter_mm * kMm);
  o.id = id;
  o.colour = colour;
  return o;
}

/// The paper's sort (Fig. 7(f), (g)): three colours, two sizes, and a white and a yellow.
Scene sortScene(const Rig& rig) {
  Scene scene;
  scene.objects = {object(rig, "r1", ObjectShape::kBall, ObjectColour::kRed, 2.0),
                   object(rig, "r2", ObjectShape::kBall, ObjectColour::kRed, 3.5),
                   object(rig, "g1", ObjectShape::kDisc, ObjectColour::kGreen, 2.0),
                   object(rig, "g2", ObjectShape::kDisc, ObjectColour::kGreen, 3.5),
                   object(rig, "b1", ObjectShape::kBall, ObjectColour::kBlue, 2.0),
                   object(rig, "b2", ObjectShape::kBall, ObjectColour::kBlue, 3.5),
                   object(rig, "y1", ObjectShape::kDisc, ObjectColour::kYellow, 2.5),
                   object(rig, "w1", ObjectShape::kBall, ObjectColour::kWhite, 3.0)};
  Obstacle wall;
  wall.kind = Obstacle::Kind::kWall;
  wall.from = Vec2(14e-3, -10e-3);
  wall.to = Vec2(14e-3, 10e-3);
  wall.radius_m = 0.5e-3;
  Obstacle post;
  post.from = post.to = Vec2(-14e-3, -12e-3);
  post.radius_m = 1.5e-3;
  scene.obstacles = {wall, post};
  return scene;
}

class ObjectTracking : public ::testing::Test {
 protected:
  ObjectTracking()
      : rig_(loadRig("paper")),
        scene_(sortScene(rig_)),
        camera_(rig_, SimCameraSettings{}, scene_),
        tracker_(rig_, estimation::TrackerSettings{}, scene_) {}

  void expectAt(const PlantState& s) {
    for (int i = 0; i < s.object_count; ++i)
      tracker_.expectObjectAt(i, s.objects[static_cast<std::size_t>(i)].position);
  }
  const Observation& see(const PlantState& s) {
    camera_.render(s, frame_);
    return tracker_.track(frame_, s.t_s);
  }
  double errorMm(const Observation& seen, const PlantState& truth, int i) const {
    const std::size_t k = static_cast<std::size_t>(i);
    return (seen.objects[k].position - truth.objects[k].position).norm() / kMm;
  }

  Rig rig_;
  Scene scene_;
  SimCamera camera_;
  Tracker tracker_;
  cv::Mat frame_;
};

/// The sort scene's objects in a cluster, some touching, the droplet beside them.
PlantState cluster() {
  PlantState s;
  s.droplet_position = Vec2(4e-3, -6e-3);
  s.droplet_sigma = 1.8;
  s.droplet_axis = Vec2(0.6, 0.8);
  const Vec2 at[] = {{-6.0, 4.0}, {-3.25, 4.0}, {-9.0, -1.0}, {-6.25, -1.0},
                     {0.0, 6.0},  {3.0, 3.0},   {-2.0, -2.0}, {8.0, 2.5}};
  for (const Vec2& p : at) s.objects[static_cast<std::size_t>(s.object_count++)].position = p * kMm;
  return s;
}

TEST_F(ObjectTracking, FindsEveryObjectOfAClutteredSceneWithinATenthOfAPixel) {
  std::mt19937 rng(5);
  std::normal_distribution<double> step(0.0, 0.05e-3);
  std::vector<std::vector<double>> errors(scene_.objects.size());
  PlantState s = cluster();
  expectAt(s);
  for (int frame = 0; frame < 150; ++frame) {
    s.t_s = 0.02 * frame;
    // Each object wanders by sub-pixel steps; r1 and r2, g1 and g2 stay touching.
    for (int i = 0; i < s.object_count; ++i)
      s.objects[static_cast<std::size_t>(i)].position += drawVec2([&] { return step(rng); });
    s.objects[1].position = s.objects[0].position + Vec2(2.75e-3, 0.0);
    s.objects[3].position = s.objects[2].position + Vec2(2.75e-3, 0.0);
    s.droplet_position += drawVec2([&] { return step(rng); });
    const Observation& seen = see(s);
    ASSERT_FALSE(seen.lost);
    ASSERT_EQ(seen.object_count, s.object_count);
    for (int i = 0; i < s.object_count; ++i) {
      ASSERT_TRUE(seen.objects[static_cast<std::size_t>(i)].found) << scene_.objects[static_cast<std::size_t>(i)].id;
      errors[static_cast<std::size_t>(i)].push_back(errorMm(seen, s, i));
    }
  }
  // The figures in docs/estimation.md.
  for (std::size_t i = 0; i < errors.size(); ++i) {
    double sum = 0.0, worst = 0.0;
    for (double e : errors[i]) {
      sum += e * e;
      worst = std::max(worst, e);
    }
    const double rms = std::sqrt(sum / static_cast<double>(errors[i].size()));
    std::printf("object %s (%s %s %.1f mm): rms %.4f mm, max %.4f mm\n", scene_.objects[i].id.c_str(),
                colourName(scene_.objects[i].colour), shapeName(scene_.objects[i].shape),
                scene_.objects[i].diameter_m / kMm, rms, worst);
    EXPECT_LT(rms, 0.03) << scene_.objects[i].id;
    EXPECT_LT(worst, 0.08) << scene_.objects[i].id;
  }
}

TEST(WhiteObjectTracking, AWhiteDiscIsFoundWhereItIsWhileTheDropletComesUpToItAndTouchesIt) {
  // The sort round a wall and a post (scenarios/manip-sort-obstacles.yaml) lost its white disc
  // whenever the droplet came within 6 mm to push it, on the paper camera, or took the floor
  // beside the droplet for it, 2.4 mm off: the droplet in the region pulled the fitted
  // background down, and the lit floor beside it looked whiter than the floor.
  const Rig rig = loadRig("paper");
  Scene scene;
  scene.objects = {object(rig, "w1", ObjectShape::kDisc, ObjectColour::kWhite, 3.0),
                   object(rig, "r1", ObjectShape::kBall, ObjectColour::kRed, 2.0)};
  const Vec2 w1(2e-3, 5e-3);
  SimCamera camera(rig, paperCameraSettings(), scene);
  Tracker tracker(rig, estimation::TrackerSettings{}, scene);
  tracker.expectObjectAt(0, w1);
  tracker.expectObjectAt(1, Vec2(-2e-3, 3e-3));
  cv::Mat frame;
  double worst_mm = 0.0;
  for (int f = 0; f < 150; ++f) {
    PlantState s;
    s.t_s = 0.02 * f;
    // From 12 mm below, stretched along its way, until its tip touches the disc.
    const double apart = std::max(12e-3 - 0.1e-3 * f, 4.1e-3);
    s.droplet_position = w1 - Vec2(0.0, apart);
    s.droplet_axis = Vec2(0.0, 1.0);
    s.droplet_sigma = 1.6;
    s.object_count = 2;
    s.objects[0].position = w1;
    s.objects[1].position = Vec2(-2e-3, 3e-3);
    camera.render(s, frame);
    const Observation& seen = tracker.track(frame, s.t_s);
    ASSERT_FALSE(seen.lost) << f;
    ASSERT_TRUE(seen.objects[0].found) << "w1 lost with the droplet " << apart / kMm << " mm from it";
    worst_mm = std::max(worst_mm, (seen.objects[0].position - w1).norm() / kMm);
  }
  // Off by its edge pixels the droplet hides where they touch, not by the droplet's size.
  EXPECT_LT(worst_mm, 0.15);
}

TEST_F(ObjectTracking, KeepsTheIdentitiesOfTwoAlikeBallsThatMeetAndPart) {
  Scene twins;
  twins.objects = {object(rig_, "left", ObjectShape::kBall, ObjectColour::kBlue, 2.0),
                   object(rig_, "right", ObjectShape::kBall, ObjectColour::kBlue, 2.0)};
  SimCamera camera(rig_, SimCameraSettings{}, twins);
  Tracker tracker(rig_, estimation::TrackerSettings{}, twins);
  PlantState s;
  s.droplet_position = Vec2(0.0, -10e-3);
  s.object_count = 2;
  // They approach along x at 2 mm/s each, touch for half a second, and part again.
  const auto place = [&](double t) {
    const double half_gap = t < 1.5 ? 4e-3 - 2e-3 * t : t < 2.0 ? 1e-3 : 1e-3 + 2e-3 * (t - 2.0);
    s.objects[0].position = Vec2(-half_gap, 2e-3 + 0.3e-3 * t);
    s.objects[1].position = Vec2(half_gap, 2e-3 + 0.3e-3 * t);
  };
  place(0.0);
  tracker.expectObjectAt(0, s.objects[0].position);
  tracker.expectObjectAt(1, s.objects[1].position);
  double worst = 0.0;
  int touching = 0;
  for (int frame = 0; frame <= 150; ++frame) {  // 3 s
    s.t_s = 0.02 * frame;
    place(s.t_s);
    touching += (s.objects[1].position - s.objects[0].position).norm() <= 2e-3 + 1e-9;
    camera.render(s, frame_);
    const Observation& seen = tracker.track(frame_, s.t_s);
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_TRUE(seen.objects[i].found) << i << " at " << s.t_s;
      worst = std::max(worst, (seen.objects[i].position - s.objects[i].position).norm());
    }
  }
  EXPECT_GT(touching, 20);
  // Never swapped: a swap would be off by their distance, 2 mm or more.
  EXPECT_LT(worst, 0.15e-3);
}

TEST_F(ObjectTracking, KeepsObjectsAndTheDropletApartWhileTheyTouch) {
  PlantState s = cluster();
  expectAt(s);
  // The droplet presses against g2 (3.5 mm green disc at (-6.25, -1)) from below.
  s.droplet_axis = Vec2::UnitY();
  s.droplet_sigma = 1.5;
  const double a = 2.5e-3 * std::sqrt(1.5);  // the long half-axis, along y
  s.droplet_position = s.objects[3].position + Vec2(0.0, -(1.75e-3 + a - 0.05e-3));
  for (int frame = 0; frame < 5; ++frame) {
    s.t_s = 0.02 * frame;
    const Observation& seen = see(s);
    ASSERT_FALSE(seen.lost);
    EXPECT_LT((seen.droplet_position - s.droplet_position).norm(), 0.1e-3);
    for (int i = 0; i < s.object_count; ++i) {
      ASSERT_TRUE(seen.objects[static_cast<std::size_t>(i)].found);
      EXPECT_LT(errorMm(seen, s, i), 0.08) << scene_.objects[static_cast<std::size_t>(i)].id;
    }
  }
}

TEST_F(ObjectTracking, KeepsAnIdentityThroughAShortOcclusion) {
  PlantState s = cluster();
  expectAt(s);
  const estimation::CameraModel model(rig_.camera);
  // b1, hidden for four frames (a shadow, a tool passing over it) while it moves on.
  const int hidden = 4;
  for (int frame = 0; frame < 12; ++frame) {
    s.t_s = 0.02 * frame;
    s.objects[4].position += Vec2(0.04e-3, 0.0);
    camera_.render(s, frame_);
    const bool covered = frame >= 4 && frame < 4 + hidden;
    if (covered) {
      const Vec2 px = model.toPixel(s.objects[4].position);
      cv::circle(frame_, cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y())), 14, cv::Scalar(200, 200, 200),
                 cv::FILLED);
    }
    const Observation& seen = tracker_.track(frame_, s.t_s);
    EXPECT_EQ(seen.objects[4].found, !covered) << frame;
    if (!covered) {
      EXPECT_LT(errorMm(seen, s, 4), 0.08) << frame;
    }
    for (int i = 0; i < s.object_count; ++i) {
      if (i != 4) {
        EXPECT_LT(errorMm(seen, s, i), 0.08) << scene_.objects[static_cast<std::size_t>(i)].id;
      }
    }
  }
}

TEST_F(ObjectTracking, FindsObjectsItWasNotToldWhereToExpect) {
  // Objects unlike each other in colour or size are identified at first sight without a hint
  // (if none of one colour touch: those are told apart by where they were last).
  Tracker fresh(rig_, estimation::TrackerSettings{}, scene_);
  PlantState s = cluster();
  s.objects[1].position += Vec2(-1e-3, -3.5e-3);
  s.objects[3].position += Vec2(1e-3, -4e-3);
  camera_.render(s, frame_);
  const Observation& seen = fresh.track(frame_, 0.0);
  for (int i = 0; i < s.object_count; ++i) {
    EXPECT_TRUE(seen.objects[static_cast<std::size_t>(i)].found) << scene_.objects[static_cast<std::size_t>(i)].id;
    EXPECT_LT(errorMm(seen, s, i), 0.08) << scene_.objects[static_cast<std::size_t>(i)].id;
  }
}

}  // namespace
}  // namespace ferro::sim
