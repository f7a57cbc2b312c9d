#include "ferro/mpc/ball_task.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "ferro/model/deformation.hpp"

namespace ferro::mpc {
namespace {

void requirePositive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(fmt::format("transport settings: {} must be finite and > 0 (got {:g})", name, value));
  }
}

const std::shared_ptr<const control::Path>& requirePath(const std::shared_ptr<const control::Path>& path) {
  if (!path) throw std::invalid_argument("BallTask: path must not be null");
  return path;
}

}  // namespace

BallTask::BallTask(const Rig& rig, std::shared_ptr<const control::Path> path, const TransportApproachSettings& settings,
                   double staging_reach_m, int object, double radius_m)
    : path_(requirePath(path)),
      settings_(settings),
      footprint_radius_m_(rig.droplet.footprint_radius_m),
      staging_reach_m_(staging_reach_m),
      contact_{rig.ball.contact_stiffness_n_per_m, rig.ball.contact_smoothing_m},
      progress_(*path_) {
  if (!(settings.push_sigma > 1.0 && settings.push_sigma < rig.deformation.sigma_max)) {
    throw std::invalid_argument(fmt::format("transport settings: push_sigma must lie in (1, {:g}) (got {:g})",
                                            rig.deformation.sigma_max, settings.push_sigma));
  }
  requirePositive("approach_speed", settings.approach_speed_m_s);
  requirePositive("staging_gap", settings.staging_gap_m);
  requirePositive("side_gap", settings.side_gap_m);
  requirePositive("arrive_tolerance", settings.arrive_tolerance_m);
  requirePositive("detach_gap", settings.detach_gap_m);
  requirePositive("done_tolerance", settings.done_tolerance_m);
  if (!(settings.return_lookahead_m >= 0.0) || !std::isfinite(settings.return_lookahead_m) ||
      !(settings.return_dead_band_m >= 0.0) || !std::isfinite(settings.return_dead_band_m)) {
    throw std::invalid_argument("transport settings: return_lookahead and return_dead_band must be finite and >= 0");
  }
  if (!(settings.detach_time_s >= 0.0)) throw std::invalid_argument("transport settings: detach_time must be >= 0");
  if (!(settings.detach_gap_m > settings.staging_gap_m + settings.arrive_tolerance_m)) {
    throw std::invalid_argument(
        "transport settings: detach_gap must exceed staging_gap + arrive_tolerance (a droplet that has just arrived "
        "behind the ball would count as detached)");
  }
  const Footprint push = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), settings.push_sigma, footprint_radius_m_);
  push_a_m_ = push.a;
  push_b_m_ = push.b;
  approach_.tolerance_m = settings.arrive_tolerance_m;
  retarget(path_, object, radius_m, settings.done_tolerance_m);
}

void BallTask::retarget(std::shared_ptr<const control::Path> path, int object, double radius_m,
                        double done_tolerance_m) {
  requirePath(path);
  if (!std::isfinite(path->length()) || !std::isfinite(path->duration())) {
    throw std::invalid_argument("BallTask: a transport path must have an end (a circle needs laps > 0)");
  }
  if (object < 0 || object >= kMaxObjects) {
    throw std::invalid_argument(fmt::format("BallTask: object {} is not an index of a scene's objects", object));
  }
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) {
    throw std::invalid_argument("BallTask: the pushed object's radius must be finite and > 0");
  }
  if (!(done_tolerance_m > 0.0) || !std::isfinite(done_tolerance_m)) {
    throw std::invalid_argument("BallTask: a push's done tolerance must be finite and > 0");
  }
  path_ = std::move(path);
  progress_ = PathProgress(*path_);
  speed_ = path_->length() / path_->duration();
  object_ = object;
  ball_radius_m_ = radius_m;
  done_tolerance_m_ = done_tolerance_m;
  approach_.standoff_m = staging_reach_m_ + ball_radius_m_ + settings_.staging_gap_m;
  approach_.side_clearance_m = push_a_m_ + ball_radius_m_ + settings_.side_gap_m;
  approach_.behind_width_m = ball_radius_m_;
  reset();
}

void BallTask::reset() {
  progress_.forget();
  away_since_s_ = -1.0;
}

bool BallTask::observe(const Estimate& estimate, double t_s) {
  const ObjectEstimate& seen_ball = estimate.objects[static_cast<size_t>(object_)];
  if (object_ >= estimate.object_count || !seen_ball.tracked || !seen_ball.position.allFinite() ||
      !estimate.droplet_position.allFinite()) {
    return false;
  }
  t_s_ = t_s;
  droplet_ = estimate.droplet_position;
  ball_ = seen_ball.position;
  frame_ = pathFrameAt(*path_, progress_.update(ball_));
  push_direction_ = pushDirectionAt(frame_);
  const Footprint seen =
      Footprint::fromSigma(droplet_, estimate.droplet_axis, std::max(estimate.droplet_sigma, 1.0), footprint_radius_m_);
  gap_ = contactForce(seen, ball_, ball_radius_m_, contact_).gap_m;
  const bool away = gap_ > settings_.detach_gap_m || !behind();
  if (!away) {
    away_since_s_ = -1.0;
  } else if (away_since_s_ < 0.0) {
    away_since_s_ = t_s;
  }
  return true;
}

bool BallTask::done() const { return progress() >= path_->length() - done_tolerance_m_; }

bool BallTask::behind() const { return (droplet_ - ball_).dot(push_direction_) < 0.0; }

Vec2 BallTask::pushDirectionAt(const PathFrame& f) const {
  if (settings_.return_lookahead_m <= 0.0) return f.tangent;
  const double d = offset();
  const double beyond = std::copysign(std::max(std::abs(d) - settings_.return_dead_band_m, 0.0), d);
  return (settings_.return_lookahead_m * f.tangent - beyond * f.normal).normalized();
}

bool BallTask::detached() const { return away_since_s_ >= 0.0 && t_s_ - away_since_s_ >= settings_.detach_time_s; }

void BallTask::startApproach() { carrot_ = droplet_; }

const Vec2& BallTask::approachCarrot(double dt_s) {
  const Vec2 waypoint = approachWaypoint(droplet_, ball_, push_direction_, approach_);
  carrot_ = stepTowards(carrot_, waypoint, settings_.approach_speed_m_s * dt_s);
  return carrot_;
}

Vec2 BallTask::stagingPoint() const { return ball_ - approach_.standoff_m * push_direction_; }

bool BallTask::arrived() const { return (droplet_ - stagingPoint()).norm() <= settings_.arrive_tolerance_m; }

}  // namespace ferro::mpc
