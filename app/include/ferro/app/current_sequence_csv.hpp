#pragma once
// `ferro coils --sequence FILE.csv`: coil currents as steps. The header is
// t_s,i1_a,i2_a,i3_a,i4_a,i5_a; each row's currents [A] are driven from its t_s [s] until the
// next row's, and the last row ends the sequence, so its currents must be zero. Read strictly:
// every problem is a ConfigError naming the file, the line and the column.

#include <string>

#include "ferro/hardware/current_schedule.hpp"

namespace ferro::app {

/// Throws ConfigError for an unreadable file, a wrong header, a value that is not a finite
/// number, a current beyond ±max_current_a, times that do not increase, a last row that is not
/// zero, or fewer than two rows.
hardware::CurrentSchedule readCurrentSequence(const std::string& file, double max_current_a);
/// The same from CSV text; `label` names it in messages.
hardware::CurrentSchedule parseCurrentSequence(const std::string& text, const std::string& label, double max_current_a);

}  // namespace ferro::app
