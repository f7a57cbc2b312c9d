#include "ferro/app/coils_run.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "ferro/app/output_paths.hpp"
#include "ferro/hardware/coil_health.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/model/input_file.hpp"

namespace ferro::app {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::string amps(const Currents& currents) {
  std::string text;
  char cell[16];
  for (int c = 0; c < kNumCoils; ++c) {
    std::snprintf(cell, sizeof cell, "%s%+.3f", c == 0 ? "" : " ", currents(c));
    text += cell;
  }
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
    char head[96];
    std::snprintf(head, sizeof head, "step %d of %zu, %.3f-%.3f s: sent ", step_ + 1, schedule_.steps().size(),
                  s.start_s, schedule_.stepEndS(step_));
    out_ << head << amps(s.currents) << "; measured " << amps(measured);
    if (measured_cycles_ > 0) {
      out_ << " (mean of " << measured_cycles_ << " cycle" << (measured_cycles_ > 1 ? "s" : "") << ")\n";
    } else {
      out_ << " (its last cycle)\n";
    }
    // The dead-coil rule of the rig loop (CoilHealthSettings), said rather than acted on here.
    const hardware::CoilHealthSettings health;
    for (int c = 0; c < kNumCoils; ++c) {
      if (std::abs(s.currents(c)) >= health.min_command_a &&
          std::abs(measured(c)) < health.max_measured_fraction * std::abs(s.currents(c))) {
        char warning[160];
        std::snprintf(warning, sizeof warning,
                      "  coil %d measured %+.3f A of %+.3f A: an open winding, a loose connector or a dead driver stage?\n",
                      c + 1, measured(c), s.currents(c));
        out_ << warning;
      }
    }
    out_.flush();
    measured_sum_.setZero();
    measured_cycles_ = 0;
    step_ = -1;
  }

 private:
  void writeLog(const hardware::DriveCycle& c) {
    std::fprintf(log_, "%.4f,%d", c.t_s, c.step + 1);
    for (int i = 0; i < kNumCoils; ++i) std::fprintf(log_, ",%.4f", c.sent(i));
    for (int i = 0; i < kNumCoils; ++i) std::fprintf(log_, ",%.4f", c.measured(i));
    std::fputc('\n', log_);
    if (std::fflush(log_) != 0) throw std::runtime_error(std::string("writing the log failed: ") + std::strerror(errno));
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
    return std::invalid_argument("--set: " + why + " (expected COIL=AMPS,... with coils 1.." +
                                 std::to_string(kNumCoils) + ", e.g. 1=0.5,3=-0.5), got " + quoteExcerpt(text));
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
    if (coil_text.empty() || *end != '\0' || coil < 1 || coil > kNumCoils) throw bad("no coil '" + coil_text.substr(0, 20) + "'");
    if (named[coil - 1]) throw bad("coil " + std::to_string(coil) + " is named twice");
    named[coil - 1] = true;
    const double value = std::strtod(value_text.c_str(), &end);
    if (value_text.empty() || *end != '\0' || !std::isfinite(value)) {
      throw bad("coil " + std::to_string(coil) + ": '" + value_text.substr(0, 20) + "' is not a finite number");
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
    if (!log) throw std::invalid_argument(options.log + ": cannot create the log: " + std::strerror(errno));
    std::fputs("t_s,step,i1_a,i2_a,i3_a,i4_a,i5_a,meas_i1_a,meas_i2_a,meas_i3_a,meas_i4_a,meas_i5_a\n", log.get());
  }
  hardware::SerialCoilDriver driver(options.port, rig.coils.max_current_a, options.driver);
  char head[160];
  std::snprintf(head, sizeof head, "coils on %s: rig %s (limit %.3f A), a command every %.0f ms\n", options.port.c_str(),
                rig.name.c_str(), rig.coils.max_current_a, rig.cycle_s * 1e3);
  out << head << std::flush;
  hardware::RealTimeClock clock(rig.cycle_s);
  StepPrinter printer(schedule, log.get(), out);
  const hardware::DriveResult result = hardware::driveSchedule(schedule, driver, clock, printer, options.stop);
  printer.finishStep();
  const hardware::DriverStatus& link = result.driver;
  char tail[256];
  std::snprintf(tail, sizeof tail,
                "%s; coils commanded to zero, the DSP measures %s; link %lld commands, %lld replies, %lld missing, "
                "%lld late, %lld corrupt\n",
                result.message.c_str(), amps(link.measured).c_str(), static_cast<long long>(link.commands),
                static_cast<long long>(link.replies), static_cast<long long>(link.missing_replies),
                static_cast<long long>(link.late_replies), static_cast<long long>(link.corrupt_replies));
  out << tail << std::flush;
  return result;
}

}  // namespace ferro::app
