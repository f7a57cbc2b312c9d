#include "ferro/app/run_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro::app {

namespace {
constexpr double kToMm = 1e3;
constexpr double kToDeg = 180.0 / M_PI;
}  // namespace

RunLog::RunLog(const std::string& path, const std::vector<std::string>& object_ids)
    : path_(path), object_columns_(object_ids.size() > 1 ? static_cast<int>(object_ids.size()) : 0) {
  if (object_columns_ > kMaxObjects) throw std::invalid_argument("RunLog: more than kMaxObjects objects");
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error(path + ": cannot create the log: " + std::strerror(errno));
  }
  std::fputs(
      "t_s,droplet_x_mm,droplet_y_mm,droplet_angle_deg,droplet_sigma,est_x_mm,est_y_mm,ball_x_mm,ball_y_mm,"
      "ref_x_mm,ref_y_mm,i1_a,i2_a,i3_a,i4_a,i5_a,power_w,solve_ms,status,iterations,ref_angle_deg,"
      "grab_ms,track_ms,estimate_ms,send_ms,cycle_ms,overrun,lost,stop,"
      "trial_points,regularized,virtual_ms,cmd_i1_a,cmd_i2_a,cmd_i3_a,cmd_i4_a,cmd_i5_a,mobility_gain,drag_gain,coil_gain_1,coil_gain_2,coil_gain_3,coil_gain_4,coil_gain_5",
      file_);
  for (int i = 0; i < object_columns_; ++i) {
    const std::string& id = object_ids[static_cast<std::size_t>(i)];
    fmt::print(file_, ",obj_{0}_x_mm,obj_{0}_y_mm,obj_{0}_est_x_mm,obj_{0}_est_y_mm", id);
  }
  std::fputs("\n", file_);
  if (std::fflush(file_) != 0) {
    const int error = errno;
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path + ": cannot write the log: " + std::strerror(error));
  }
}

RunLog::~RunLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void RunLog::write(const CycleRecord& r) {
  // The row is formatted in a stack buffer (a row is ~300 bytes, ten objects' columns add ~400,
  // the buffer's inline 1024) and written whole, so a failed write is seen here, with errno.
  fmt::basic_memory_buffer<char, 1024> row;
  auto out = std::back_inserter(row);
  fmt::format_to(out, "{:.4f},", r.t_s);
  if (r.has_droplet) {
    fmt::format_to(out, "{:.5f},{:.5f},{:.3f},{:.4f},", r.droplet.x() * kToMm, r.droplet.y() * kToMm,
                   r.droplet_angle_rad * kToDeg, r.droplet_sigma);
  } else {
    fmt::format_to(out, ",,,,");
  }
  fmt::format_to(out, "{:.5f},{:.5f},", r.estimate.x() * kToMm, r.estimate.y() * kToMm);
  if (r.has_ball) {
    fmt::format_to(out, "{:.5f},{:.5f},", r.ball.x() * kToMm, r.ball.y() * kToMm);
  } else {
    fmt::format_to(out, ",,");
  }
  fmt::format_to(out, "{:.5f},{:.5f},", r.reference.x() * kToMm, r.reference.y() * kToMm);
  for (int i = 0; i < kNumCoils; ++i) fmt::format_to(out, "{:.5f},", r.currents(i));
  fmt::format_to(out, "{:.4f},{:.4f},{},{},", r.power_w, r.solve_ms, r.status, r.iterations);
  if (r.has_ref_angle) fmt::format_to(out, "{:.3f}", r.ref_angle_deg);
  fmt::format_to(out, ",{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{},{},{},{:.4f}", r.grab_ms, r.track_ms, r.estimate_ms,
                 r.send_ms, r.cycle_ms, r.overrun ? 1 : 0, r.lost ? 1 : 0, r.stop, r.trial_points, r.regularized,
                 r.virtual_ms);
  for (int i = 0; i < kNumCoils; ++i) fmt::format_to(out, ",{:.5f}", r.commanded(i));
  fmt::format_to(out, ",{:.4f},{:.4f}", r.mobility_gain, r.drag_gain);
  for (int i = 0; i < kNumCoils; ++i) fmt::format_to(out, ",{:.4f}", r.coil_gains(i));
  for (int i = 0; i < object_columns_; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (r.has_object[k]) {
      fmt::format_to(out, ",{:.5f},{:.5f}", r.objects[k].x() * kToMm, r.objects[k].y() * kToMm);
    } else {
      fmt::format_to(out, ",,");
    }
    if (r.has_object_estimate[k]) {
      fmt::format_to(out, ",{:.5f},{:.5f}", r.object_estimates[k].x() * kToMm, r.object_estimates[k].y() * kToMm);
    } else {
      fmt::format_to(out, ",,");
    }
  }
  fmt::format_to(out, "\n");
  if (std::fwrite(row.data(), 1, row.size(), file_) != row.size() || std::fflush(file_) != 0) {
    throw std::runtime_error(path_ + ": writing the log failed: " + std::strerror(errno));
  }
}

}  // namespace ferro::app
