#pragma once
// `ferro coils`: the coils driven by hand through the same SerialCoilDriver as `ferro rig` — a
// set of currents held for a while, a pulse on one coil, or a sequence of steps from a CSV
// file — at the rig's cycle, with the DSP's measured currents printed for each step and
// optionally logged every cycle. Zero currents at the end, on a stop signal and on any error.

#include <iosfwd>
#include <string>

#include "ferro/hardware/current_schedule.hpp"
#include "ferro/hardware/schedule_drive.hpp"
#include "ferro/hardware/serial_coil_driver.hpp"
#include "ferro/hardware/stop_request.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::app {

/// "1=0.5,3=-0.5": currents by 1-based coil [A], the others zero. Throws InputError for
/// another form, a coil outside 1..5 or named twice, or a value that is not a finite number.
Currents parseCoilCurrents(const std::string& text);

struct CoilsOptions {
  /// The DSP's serial port, e.g. /dev/ttyUSB0 or the path `ferro dsp-emulator` prints.
  std::string port;
  hardware::SerialCoilDriverSettings driver;
  /// Every cycle as CSV (t_s, step, i1_a .. i5_a sent, meas_i1_a .. meas_i5_a measured); empty
  /// for none.
  std::string log;
  /// Ends the drive early, coils zeroed, when it fires; null for none.
  const hardware::StopRequest* stop = nullptr;
};

/// Drives `schedule` (checked against the rig's limit when it was built) on the rig's cycle and
/// writes one line per step to `out`: the currents sent and the mean the DSP measured over the
/// second half of the step's hold, with a warning for a coil that measures almost nothing of a
/// clear command. Throws std::invalid_argument (a bad port or log path) and std::runtime_error
/// (a DSP that does not answer) before any current is sent; returns how the drive ended.
hardware::DriveResult runCoils(const Rig& rig, const hardware::CurrentSchedule& schedule, const CoilsOptions& options,
                               std::ostream& out);

}  // namespace ferro::app
