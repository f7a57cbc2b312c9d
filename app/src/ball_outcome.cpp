#include "ferro/app/ball_outcome.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace ferro::app {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

BallOutcome::BallOutcome(std::shared_ptr<const control::Path> path) : path_(std::move(path)), progress_(*path_) {}

bool BallOutcome::observe(double t_s, const Vec2& ball) {
  if (!progress_.started()) {
    progress_.reset(ball);
    start_ = ball;
  }
  const double s = progress_.update(ball);
  if (completed_) return false;
  if (!pushed_ && (ball - start_).norm() >= kFirstPushM) {
    pushed_ = true;
    push_t_s_ = t_s;
    push_s_m_ = s;
  }
  end_t_s_ = t_s;
  end_s_m_ = s;
  completed_ = s >= path_->length() - kCompletionToleranceM;
  return pushed_;
}

double BallOutcome::progress() const {
  if (!progress_.started()) return 0.0;
  return std::clamp(progress_.arcLength() / path_->length(), 0.0, 1.0);
}

double BallOutcome::timeToComplete() const { return completed_ && pushed_ ? end_t_s_ - push_t_s_ : kNaN; }

double BallOutcome::speed() const {
  if (!pushed_ || end_t_s_ <= push_t_s_) return kNaN;
  return (end_s_m_ - push_s_m_) / (end_t_s_ - push_t_s_);
}

double BallOutcome::firstPushTime() const { return pushed_ ? push_t_s_ : kNaN; }

}  // namespace ferro::app
