#pragma once
// The annotated view of a run, like the paper's time-lapse figures: over each camera frame the
// reference path and the point on it now, the trail of tracked positions, the tracked footprint
// with its long axis, the ball, and the controller's planned path when it has one. The annotated
// video (`ferro sim --overlay`) and the console's live image (with guides: a scale bar and the
// coils' directions, in thicker lines) are drawn by it.

#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/estimation/observation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/control/reference.hpp"

namespace ferro::console {

/// A controller's plan over its horizon, x_0 first [m]; none when count is 0.
struct PlanView {
  const Vec2* points = nullptr;
  std::size_t count = 0;
};

class Overlay {
 public:
  /// The reference path is drawn as sampled over [0, duration_s]; `cycles` sizes the trail.
  /// `line_px` is the width of every line.
  Overlay(const Rig& rig, const control::Reference& reference, double duration_s, int cycles, int line_px = 1);

  /// No path until setPath gives one.
  Overlay(const Rig& rig, int cycles, int line_px);

  /// Draws another path from now on: `reference` sampled over [from_s, to_s]; none when
  /// `reference` is null. Forgets the trail.
  void setPath(const control::Reference* reference, double from_s, double to_s);
  /// Circles drawn on every frame from now on: a task's goals (sort regions, arrange targets).
  struct Circle {
    Vec2 center = Vec2::Zero();
    double radius_m = 0.0;
  };
  void setGoals(std::vector<Circle> goals) { goals_ = std::move(goals); }
  /// Every object the tracker finds is drawn at its own size (else only the ball, the rig's size).
  void setScene(const Scene& scene);
  /// A 10 mm scale bar in a corner and, at the image's edge, an arrow towards each coil with
  /// its number.
  void drawGuides(cv::Mat& out) const;

  /// Draws over a copy of `frame` into `out`, with the droplet's and the ball's planned paths:
  /// the ball's as a line with a dot at each node and, dashed, the ball where the plan has it at
  /// the horizon's end (a ball pushed at 1.1 mm/s moves under a millimetre in a horizon).
  void draw(const cv::Mat& frame, const estimation::Observation& seen, const control::ReferenceSample& reference,
            PlanView droplet_plan, PlanView ball_plan, double t_s, cv::Mat& out);
  /// Adds what `seen` tracked to the trail without drawing (draw() does this too): for a frame
  /// nobody looks at, so that the next one drawn still shows the whole way.
  void follow(const estimation::Observation& seen);

 private:
  /// World point to a sub-pixel drawing coordinate (shifted by kShift bits).
  cv::Point toDrawing(const Vec2& world_m) const;

  Rig rig_;
  estimation::CameraModel camera_;
  int line_px_;
  /// The trail's capacity: it restarts when full rather than grow.
  std::size_t trail_capacity_;
  std::vector<cv::Point> path_;
  std::vector<cv::Point> trail_;
  std::vector<cv::Point> planned_;
  std::vector<Circle> goals_;
  /// The scene's objects' radii [m], indexed like Scene::objects; empty: the ball alone.
  std::vector<double> object_radii_m_;
};

}  // namespace ferro::console
