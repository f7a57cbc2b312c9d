#include "ferro/app/tracks_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "ferro/model/deformation.hpp"

namespace ferro::app {
namespace {
constexpr double kToMm = 1e3;
constexpr double kToDeg = 180.0 / M_PI;
}  // namespace

TracksCsv::TracksCsv(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot create the tracks file: " + std::strerror(errno));
  std::fputs("frame,t_s,droplet_x_mm,droplet_y_mm,droplet_angle_deg,droplet_sigma,ball_x_mm,ball_y_mm,lost\n", file_);
  std::fflush(file_);
}

TracksCsv::~TracksCsv() {
  if (file_ != nullptr) std::fclose(file_);
}

void TracksCsv::write(std::int64_t frame, const estimation::Observation& o) {
  std::fprintf(file_, "%lld,%.4f,", static_cast<long long>(frame), o.t_s);
  if (o.lost) {
    std::fputs(",,,,", file_);
  } else {
    // The axis is axial: its angle is reported in [-90, 90).
    const double angle = axialAngleDifference(std::atan2(o.droplet_axis.y(), o.droplet_axis.x()), 0.0);
    std::fprintf(file_, "%.5f,%.5f,%.3f,%.4f,", o.droplet_position.x() * kToMm, o.droplet_position.y() * kToMm,
                 angle * kToDeg, o.droplet_sigma);
  }
  if (o.ball_found) {
    std::fprintf(file_, "%.5f,%.5f,", o.ball_position.x() * kToMm, o.ball_position.y() * kToMm);
  } else {
    std::fputs(",,", file_);
  }
  std::fprintf(file_, "%d\n", o.lost ? 1 : 0);
  if (std::fflush(file_) != 0) throw std::runtime_error(path_ + ": writing the tracks failed");
}

}  // namespace ferro::app
