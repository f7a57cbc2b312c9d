#include "ferro/app/coils_run.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "ferro/app/output_paths.hpp"
#include "ferro/hardware/coil_health.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/model/input_file.hpp"

namespace ferro::app {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::string amps(const Currents& currents) {
  std::string text;
  for (int c = 0; c < kNumCoils; ++c)
    fmt::format_to(std::back_inserter(text), "{}{:+.3f}", c == 0 ? "" : " ", currents(c));
  return text + " A";
}

/// Prints a line per step when it ends: what was sent, and the mean measured over the second
/// half of its hold (after its ramp), where the coils' L/R transient has died away.
class StepPrinter final : public hardware::DriveObserver {
 public:
  StepPrinter(const hardware::CurrentSchedule& schedule, std::FILE* log, std::ostream& out)
      : schedule_(schedule), log_(log), out_(out) {}

  void onCycle(const hardware::DriveCycle& c) override {
    if (c.step != step_) finishStep();
    step_ = c.step;
    if (step_ >= 0) {
      const hardware::CurrentStep& s = schedule_.steps()[static_cast<std::size_t>(step_)];
      const double held_from = s.start_s + s.ramp_s;
      if (c.t_s >= held_from + 0.5 * (schedule_.stepEndS(step_) - held_from)) {
        measured_sum_ += c.measured;
        ++measured_cycles_;
      }
      // A short step may have no cycle in its second half: its last cycle stands for it.
      last_measured_ = c.measured;
    }
    if (log_ != nullptr) writeLog(c);
  }

  /// The line of the step still open, if any.
  void finishStep() {
    if (step_ < 0) return;
    const hardware::CurrentStep& s = schedule_.steps()[static_cast<std::size_t>(step_)];
    const Currents measured = measured_cycles_ > 0 ? Currents(measured_sum_ / measured_cycles_) : last_measured_;
    fmt::print(out_, "step {} of {}, {:.3f}-{:.3f} s: sent {}; measured {}", step_ + 1, schedule_.steps().size(),
               s.start_s, schedule_.stepEndS(step_), amps(s.currents), amps(measured));
    if (measured_cycles_ > 0) {
      fmt::print(out_, " (mean of {} cycle{})\n", measured_cycles_, measured_cycles_ > 1 ? "s" : "");
    } else {
      fmt::print(out_, " (its last cycle)\n");
    }
    // The dead-coil rule of the rig loop (CoilHealthSettings), said rather than acted on here.
    const hardware::CoilHealthSettings health;
    for (int c = 0; c < kNumCoils; ++c) {
      if (std::abs(s.currents(c)) >= health.min_command_a &&
          std::abs(measured(c)) < health.max_measured_fraction * std::abs(s.currents(c))) {
        fmt::print(
            out_,
            "  coil {} measured {:+.3f} A of {:+.3f} A: an open winding, a loose connector or a dead driver stage?\n",
            c + 1, measured(c), s.currents(c));
      }
    }
    out_.flush();
    measured_sum_.setZero();
    measured_cycles_ = 0;
    step_ = -1;
  }

 private:
  void writeLog(const hardware::DriveCycle& c) {
    fmt::print(log_, "{:.4f},{},{:.4f},{:.4f}\n", c.t_s, c.step + 1,
               fmt::join(c.sent.data(), c.sent.data() + kNumCoils, ","),
               fmt::join(c.measured.data(), c.measured.data() + kNumCoils, ","));
    if (std::fflush(log_) != 0)
      throw std::runtime_error(fmt::format("writing the log failed: {}", std::strerror(errno)));
  }

  const hardware::CurrentSchedule& schedule_;
  std::FILE* log_;
  std::ostream& out_;
  int step_ = -1;
  Currents measured_sum_ = Currents::Zero();
  int measured_cycles_ = 0;
  Currents last_measured_ = Currents::Zero();
};

}  // namespace

Currents parseCoilCurrents(const std::string& text) {
  const auto bad = [&text](const std::string& why) {
    return InputError(fmt::format("--set: {} (expected COIL=AMPS,... with coils 1..{}, e.g. 1=0.5,3=-0.5), got {}", why,
                                  kNumCoils, quoteExcerpt(text)));
  };
  Currents currents = Currents::Zero();
  bool named[kNumCoils] = {};
  std::stringstream items(text);
  int count = 0;
  for (std::string item; std::getline(items, item, ',');) {
    ++count;
    const std::size_t equals = item.find('=');
    if (equals == std::string::npos) throw bad("'" + item.substr(0, 20) + "' has no '='");
    const std::string coil_text = item.substr(0, equals);
    const std::string value_text = item.substr(equals + 1);
    char* end = nullptr;
    const long coil = std::strtol(coil_text.c_str(), &end, 10);
    if (coil_text.empty() || *end != '\0' || coil < 1 || coil > kNumCoils)
      throw bad("no coil '" + coil_text.substr(0, 20) + "'");
    if (named[coil - 1]) throw bad(fmt::format("coil {} is named twice", coil));
    named[coil - 1] = true;
    const double value = std::strtod(value_text.c_str(), &end);
    if (value_text.empty() || *end != '\0' || !std::isfinite(value)) {
      throw bad(fmt::format("coil {}: '{}' is not a finite number", coil, value_text.substr(0, 20)));
    }
    currents(static_cast<int>(coil - 1)) = value;
  }
  if (count == 0 || text.back() == ',') throw bad("an empty item");
  return currents;
}

hardware::DriveResult runCoils(const Rig& rig, const hardware::CurrentSchedule& schedule, const CoilsOptions& options,
                               std::ostream& out) {
  std::unique_ptr<std::FILE, FileCloser> log;
  if (!options.log.empty()) {
    requireWritableFile(options.log, "--log");
    log.reset(std::fopen(options.log.c_str(), "w"));
    if (!log) throw InputError(fmt::format("{}: cannot create the log: {}", options.log, std::strerror(errno)));
    std::fputs("t_s,step,i1_a,i2_a,i3_a,i4_a,i5_a,meas_i1_a,meas_i2_a,meas_i3_a,meas_i4_a,meas_i5_a\n", log.get());
  }
  hardware::SerialCoilDriver driver(options.port, rig.coils.max_current_a, options.driver);
  fmt::print(out, "coils on {}: rig {} (limit {:.3f} A), a command every {:.0f} ms\n", options.port, rig.name,
             rig.coils.max_current_a, rig.cycle_s * 1e3);
  out << std::flush;
  hardware::RealTimeClock clock(rig.cycle_s);
  StepPrinter printer(schedule, log.get(), out);
  const hardware::DriveResult result = hardware::driveSchedule(schedule, driver, clock, printer, options.stop);
  printer.finishStep();
  const hardware::DriverStatus& link = result.driver;
  fmt::print(
      out,
      "{}; coils commanded to zero, the DSP measures {}; link {} commands, {} replies, {} missing, {} late, {} corrupt\n",
      result.message, amps(link.measured), link.commands, link.replies, link.missing_replies, link.late_replies,
      link.corrupt_replies);
  out << std::flush;
  return result;
}

}  // namespace ferro::app
