#include "ferro/console/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include "ferro/model/deformation.hpp"

namespace ferro::console {
namespace {

/// Fractional bits of the drawing coordinates: sub-pixel positions are drawn as such.
constexpr int kShift = 4;
constexpr double kShiftScale = 1 << kShift;
/// Reference samples per second of the run, enough for a smooth circle at the paper's rates.
constexpr double kPathSamplesPerSecond = 20.0;
constexpr int kMinPathSamples = 200;

const cv::Scalar kReferenceColour(80, 200, 80);
const cv::Scalar kTrailColour(0, 200, 255);
const cv::Scalar kTrackedColour(255, 255, 0);
const cv::Scalar kBallColour(255, 0, 255);
const cv::Scalar kPlanColour(255, 128, 0);
const cv::Scalar kBallPlanColour(180, 120, 255);
/// Dashes of the planned ball's outline.
constexpr int kBallPlanDashes = 12;
const cv::Scalar kTextColour(255, 255, 255);
const cv::Scalar kCoilColour(60, 60, 255);
constexpr double kScaleBarMm = 10.0;
/// Length of a coil's arrow [px].
constexpr double kCoilArrowPx = 24.0;

}  // namespace

Overlay::Overlay(const Rig& rig, const control::Reference& reference, double duration_s, int cycles, int line_px)
    : rig_(rig),
      camera_(rig.camera),
      line_px_(std::max(1, line_px)),
      trail_capacity_(static_cast<std::size_t>(std::max(cycles, 1))) {
  setPath(&reference, 0.0, duration_s);
  trail_.reserve(trail_capacity_);
}

Overlay::Overlay(const Rig& rig, int cycles, int line_px)
    : rig_(rig),
      camera_(rig.camera),
      line_px_(std::max(1, line_px)),
      trail_capacity_(static_cast<std::size_t>(std::max(cycles, 1))) {
  trail_.reserve(trail_capacity_);
}

void Overlay::setPath(const control::Reference* reference, double from_s, double to_s) {
  path_.clear();
  trail_.clear();
  if (reference == nullptr) return;
  const double span_s = std::max(0.0, to_s - from_s);
  const int samples = std::max(kMinPathSamples, static_cast<int>(span_s * kPathSamplesPerSecond));
  path_.reserve(static_cast<std::size_t>(samples) + 1);
  for (int i = 0; i <= samples; ++i) {
    path_.push_back(toDrawing(reference->sample(from_s + span_s * i / samples).path.position));
  }
}

void Overlay::setScene(const Scene& scene) {
  object_radii_m_.clear();
  for (const SceneObject& object : scene.objects) object_radii_m_.push_back(object.diameter_m / 2.0);
}

void Overlay::drawGuides(cv::Mat& out) const {
  const double px_per_mm = 1e-3 / camera_.metresPerPixel();
  const int margin = 12;
  const cv::Point bar_end(out.cols - margin, out.rows - margin);
  const cv::Point bar_start(bar_end.x - static_cast<int>(std::lround(kScaleBarMm * px_per_mm)), bar_end.y);
  cv::line(out, bar_start, bar_end, kTextColour, line_px_ + 1, cv::LINE_AA);
  cv::putText(out, fmt::format("{:.0f} mm", kScaleBarMm), bar_start + cv::Point(0, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              kTextColour, 1, cv::LINE_AA);
  // Each coil's direction from the dish centre, at the edge of the image.
  const Vec2 centre = camera_.toPixel(Vec2::Zero());
  const double reach = 0.5 * std::min(out.cols, out.rows) - 2.0 * margin;
  for (int c = 0; c < kNumCoils; ++c) {
    const double a = rig_.coils.angle_rad[static_cast<std::size_t>(c)];
    const Vec2 dir = camera_.toImageDirection(Vec2(std::cos(a), std::sin(a)));
    const Vec2 tip = centre + reach * dir;
    const Vec2 tail = centre + (reach - kCoilArrowPx) * dir;
    cv::arrowedLine(out, cv::Point(static_cast<int>(tail.x()), static_cast<int>(tail.y())),
                    cv::Point(static_cast<int>(tip.x()), static_cast<int>(tip.y())), kCoilColour, line_px_, cv::LINE_AA,
                    0, 0.3);
    const Vec2 label = centre + (reach - kCoilArrowPx - 10.0) * dir;
    cv::putText(out, fmt::format("{}", c + 1),
                cv::Point(static_cast<int>(label.x()) - 4, static_cast<int>(label.y()) + 5), cv::FONT_HERSHEY_SIMPLEX,
                0.45, kCoilColour, 1, cv::LINE_AA);
  }
}

cv::Point Overlay::toDrawing(const Vec2& world_m) const {
  const Vec2 px = camera_.toPixel(world_m) * kShiftScale;
  return cv::Point(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
}

void Overlay::follow(const estimation::Observation& seen) {
  if (trail_.size() == trail_capacity_) trail_.clear();
  if (!seen.lost) trail_.push_back(toDrawing(seen.droplet_position));
}

void Overlay::draw(const cv::Mat& frame, const estimation::Observation& seen, const control::ReferenceSample& reference,
                   PlanView droplet_plan, PlanView ball_plan, double t_s, cv::Mat& out) {
  frame.copyTo(out);
  if (path_.size() > 1) cv::polylines(out, path_, false, kReferenceColour, line_px_, cv::LINE_AA, kShift);
  follow(seen);
  if (trail_.size() > 1) cv::polylines(out, trail_, false, kTrailColour, line_px_, cv::LINE_AA, kShift);

  const cv::Point target = toDrawing(reference.path.position);
  const int arm = static_cast<int>(4 * kShiftScale);
  cv::line(out, target - cv::Point(arm, 0), target + cv::Point(arm, 0), kReferenceColour, line_px_, cv::LINE_AA,
           kShift);
  cv::line(out, target - cv::Point(0, arm), target + cv::Point(0, arm), kReferenceColour, line_px_, cv::LINE_AA,
           kShift);

  if (droplet_plan.count > 0) {
    planned_.clear();
    for (std::size_t i = 0; i < droplet_plan.count; ++i) planned_.push_back(toDrawing(droplet_plan.points[i]));
    cv::polylines(out, planned_, false, kPlanColour, line_px_, cv::LINE_AA, kShift);
  }
  const int ball_radius =
      static_cast<int>(std::lround(0.5 * rig_.ball.diameter_m / camera_.metresPerPixel() * kShiftScale));
  if (ball_plan.count > 0) {
    planned_.clear();
    for (std::size_t i = 0; i < ball_plan.count; ++i) planned_.push_back(toDrawing(ball_plan.points[i]));
    cv::polylines(out, planned_, false, kBallPlanColour, line_px_, cv::LINE_AA, kShift);
    for (const cv::Point& node : planned_) {
      cv::circle(out, node, static_cast<int>(line_px_ * kShiftScale), kBallPlanColour, cv::FILLED, cv::LINE_AA, kShift);
    }
    const double dash_deg = 360.0 / (2 * kBallPlanDashes);
    for (int d = 0; d < kBallPlanDashes; ++d) {
      cv::ellipse(out, planned_.back(), cv::Size(ball_radius, ball_radius), 0.0, 2 * d * dash_deg,
                  (2 * d + 1) * dash_deg, kBallPlanColour, line_px_, cv::LINE_AA, kShift);
    }
  }
  if (!seen.lost) {
    const Footprint f = Footprint::fromSigma(seen.droplet_position, seen.droplet_axis, seen.droplet_sigma,
                                             rig_.droplet.footprint_radius_m);
    const double to_px = 1.0 / camera_.metresPerPixel();
    // Drawn as the ideal lens's ellipse at the recorded centre: the lens bends a droplet's
    // outline by a small fraction of a pixel.
    const Vec2 image_axis = camera_.toImageDirection(f.axis);
    const double angle_deg = std::atan2(image_axis.y(), image_axis.x()) * 180.0 / M_PI;
    const cv::Size axes(static_cast<int>(std::lround(f.a * to_px * kShiftScale)),
                        static_cast<int>(std::lround(f.b * to_px * kShiftScale)));
    const cv::Point centre = toDrawing(f.center);
    cv::ellipse(out, centre, axes, angle_deg, 0.0, 360.0, kTrackedColour, line_px_, cv::LINE_AA, kShift);
    cv::line(out, toDrawing(f.center - f.a * f.axis), toDrawing(f.center + f.a * f.axis), kTrackedColour, line_px_,
             cv::LINE_AA, kShift);
  }
  const double to_shifted_px = kShiftScale / camera_.metresPerPixel();
  for (const Circle& goal : goals_) {
    cv::circle(out, toDrawing(goal.center), static_cast<int>(std::lround(goal.radius_m * to_shifted_px)),
               kReferenceColour, line_px_, cv::LINE_AA, kShift);
  }
  if (object_radii_m_.empty() || seen.object_count == 0) {
    if (seen.ball_found)
      cv::circle(out, toDrawing(seen.ball_position), ball_radius, kBallColour, line_px_, cv::LINE_AA, kShift);
  } else {
    const int n = std::min(seen.object_count, static_cast<int>(object_radii_m_.size()));
    for (int i = 0; i < n; ++i) {
      const estimation::ObjectObservation& object = seen.objects[static_cast<std::size_t>(i)];
      if (!object.found) continue;
      cv::circle(out, toDrawing(object.position),
                 static_cast<int>(std::lround(object_radii_m_[static_cast<std::size_t>(i)] * to_shifted_px)),
                 kBallColour, line_px_, cv::LINE_AA, kShift);
    }
  }
  const std::string text = fmt::format("t = {:.2f} s{}", t_s, seen.lost ? "  LOST" : "");
  cv::putText(out, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, kTextColour, 1, cv::LINE_AA);
}

}  // namespace ferro::console
