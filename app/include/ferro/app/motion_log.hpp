#pragma once
// A run's log.csv (app/run_log.hpp) read back as the droplet's motion under the currents sent,
// for `ferro identify`: t_s, droplet_x_mm, droplet_y_mm, i1_a .. i5_a, and droplet_sigma,
// droplet_angle_deg, lost when present (more columns may follow, in any order). Read strictly:
// every problem is a ConfigError naming the file, the line and the column.

#include <string>
#include <vector>

#include "ferro/model/motion_fit.hpp"

namespace ferro::app {

/// A cycle without the droplet (an empty droplet cell, or `lost` = 1) is a sample not seen.
std::vector<MotionSample> readMotionLog(const std::string& file);
/// The same from the log's text; `label` names it in messages.
std::vector<MotionSample> parseMotionLog(const std::string& text, const std::string& label);

}  // namespace ferro::app
