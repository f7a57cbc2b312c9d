#pragma once
// The annotated video of a run (`ferro sim --overlay`), like the paper's time-lapse figures:
// over each camera frame the reference path and the point on it now, the trail of tracked
// positions, the tracked footprint with its long axis, the ball, and the controller's planned
// path when it has one.

#include <vector>

#include <opencv2/core.hpp>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/estimation/observation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/control/reference.hpp"

namespace ferro::app {

class Overlay {
 public:
  /// The reference path is drawn as sampled over [0, duration_s]; `cycles` sizes the trail.
  Overlay(const Rig& rig, const control::Reference& reference, double duration_s, int cycles);

  /// Draws over a copy of `frame` into `out`.
  void draw(const cv::Mat& frame, const estimation::Observation& seen, const control::ReferenceSample& reference,
            const std::vector<Vec2>& planned, double t_s, cv::Mat& out);

 private:
  /// World point to a sub-pixel drawing coordinate (shifted by kShift bits).
  cv::Point toDrawing(const Vec2& world_m) const;

  Rig rig_;
  estimation::CameraModel camera_;
  std::vector<cv::Point> path_;
  std::vector<cv::Point> trail_;
  std::vector<cv::Point> planned_;
};

}  // namespace ferro::app
