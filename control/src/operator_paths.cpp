#include <cmath>
#include <memory>
#include <stdexcept>
#include <utility>

#include "ferro/control/reference.hpp"

namespace ferro::control {
namespace {

/// Stays at one point: the reference of a droplet held still.
class StationaryPath final : public Path {
 public:
  explicit StationaryPath(const Vec2& at) : at_(at) {}
  PathSample sample(double) const override { return atArcLength(0.0); }
  double duration() const override { return 0.0; }
  double length() const override { return 0.0; }
  double distanceTo(const Vec2& p) const override { return (p - at_).norm(); }
  double arcLengthAt(const Vec2&) const override { return 0.0; }
  PathSample atArcLength(double) const override {
    PathSample s;
    s.position = at_;
    return s;
  }

 private:
  Vec2 at_;
};

/// Another path started later: held at its start until start_s.
class DelayedPath final : public Path {
 public:
  DelayedPath(std::shared_ptr<const Path> path, double start_s) : path_(std::move(path)), start_s_(start_s) {}
  PathSample sample(double t_s) const override { return path_->sample(t_s - start_s_); }
  double duration() const override { return start_s_ + path_->duration(); }
  double length() const override { return path_->length(); }
  double distanceTo(const Vec2& p) const override { return path_->distanceTo(p); }
  double arcLengthAt(const Vec2& p) const override { return path_->arcLengthAt(p); }
  PathSample atArcLength(double s_m) const override { return path_->atArcLength(s_m); }

 private:
  std::shared_ptr<const Path> path_;
  double start_s_;
};

}  // namespace

std::unique_ptr<Path> makeStationary(const Vec2& at) {
  if (!at.allFinite()) throw std::invalid_argument("makeStationary: the point must be finite");
  return std::make_unique<StationaryPath>(at);
}

std::unique_ptr<Path> delayPath(std::shared_ptr<const Path> path, double start_s) {
  if (!path) throw std::invalid_argument("delayPath: path must not be null");
  if (!std::isfinite(start_s)) throw std::invalid_argument("delayPath: start_s must be finite");
  return std::make_unique<DelayedPath>(std::move(path), start_s);
}

}  // namespace ferro::control
