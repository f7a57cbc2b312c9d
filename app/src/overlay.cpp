#include "ferro/app/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "ferro/model/deformation.hpp"

namespace ferro::app {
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
const cv::Scalar kTextColour(255, 255, 255);

}  // namespace

Overlay::Overlay(const Rig& rig, const control::Reference& reference, double duration_s, int cycles)
    : rig_(rig), camera_(rig.camera) {
  const int samples = std::max(kMinPathSamples, static_cast<int>(duration_s * kPathSamplesPerSecond));
  path_.reserve(static_cast<std::size_t>(samples) + 1);
  for (int i = 0; i <= samples; ++i) path_.push_back(toDrawing(reference.sample(duration_s * i / samples).path.position));
  trail_.reserve(static_cast<std::size_t>(std::max(cycles, 0)));
}

cv::Point Overlay::toDrawing(const Vec2& world_m) const {
  const Vec2 px = camera_.toPixel(world_m) * kShiftScale;
  return cv::Point(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
}

void Overlay::draw(const cv::Mat& frame, const estimation::Observation& seen, const control::ReferenceSample& reference,
                   const std::vector<Vec2>& planned, double t_s, cv::Mat& out) {
  frame.copyTo(out);
  cv::polylines(out, path_, false, kReferenceColour, 1, cv::LINE_AA, kShift);
  if (!seen.lost) trail_.push_back(toDrawing(seen.droplet_position));
  if (trail_.size() > 1) cv::polylines(out, trail_, false, kTrailColour, 1, cv::LINE_AA, kShift);

  const cv::Point target = toDrawing(reference.path.position);
  const int arm = static_cast<int>(4 * kShiftScale);
  cv::line(out, target - cv::Point(arm, 0), target + cv::Point(arm, 0), kReferenceColour, 1, cv::LINE_AA, kShift);
  cv::line(out, target - cv::Point(0, arm), target + cv::Point(0, arm), kReferenceColour, 1, cv::LINE_AA, kShift);

  if (!planned.empty()) {
    planned_.clear();
    for (const Vec2& p : planned) planned_.push_back(toDrawing(p));
    cv::polylines(out, planned_, false, kPlanColour, 1, cv::LINE_AA, kShift);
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
    cv::ellipse(out, centre, axes, angle_deg, 0.0, 360.0, kTrackedColour, 1, cv::LINE_AA, kShift);
    cv::line(out, toDrawing(f.center - f.a * f.axis), toDrawing(f.center + f.a * f.axis), kTrackedColour, 1,
             cv::LINE_AA, kShift);
  }
  if (seen.ball_found) {
    const int radius = static_cast<int>(std::lround(0.5 * rig_.ball.diameter_m / camera_.metresPerPixel() * kShiftScale));
    cv::circle(out, toDrawing(seen.ball_position), radius, kBallColour, 1, cv::LINE_AA, kShift);
  }
  char text[32];
  std::snprintf(text, sizeof(text), "t = %.2f s%s", t_s, seen.lost ? "  LOST" : "");
  cv::putText(out, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, kTextColour, 1, cv::LINE_AA);
}

}  // namespace ferro::app
