#include "ferro/app/tracks_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>

#include <fmt/format.h>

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
  // Formatted whole in a stack buffer and written at once, as log.csv's rows are.
  fmt::memory_buffer row;
  auto out = std::back_inserter(row);
  fmt::format_to(out, "{},{:.4f},", frame, o.t_s);
  if (o.lost) {
    fmt::format_to(out, ",,,,");
  } else {
    // The axis is axial: its angle is reported in [-90, 90).
    const double angle = axialAngleDifference(std::atan2(o.droplet_axis.y(), o.droplet_axis.x()), 0.0);
    fmt::format_to(out, "{:.5f},{:.5f},{:.3f},{:.4f},", o.droplet_position.x() * kToMm, o.droplet_position.y() * kToMm,
                   angle * kToDeg, o.droplet_sigma);
  }
  if (o.ball_found) {
    fmt::format_to(out, "{:.5f},{:.5f},", o.ball_position.x() * kToMm, o.ball_position.y() * kToMm);
  } else {
    fmt::format_to(out, ",,");
  }
  fmt::format_to(out, "{}\n", o.lost ? 1 : 0);
  if (std::fwrite(row.data(), 1, row.size(), file_) != row.size() || std::fflush(file_) != 0) {
    throw std::runtime_error(path_ + ": writing the tracks failed");
  }
}

}  // namespace ferro::app
