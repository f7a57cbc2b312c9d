#include "ferro/app/dsp_emulator_command.hpp"

#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "ferro/hardware/stop_signal.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

/// How often the stop signal is looked at when nothing else wakes the emulator [s].
constexpr double kServeSliceS = 0.05;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

int serveDspEmulator(const DspEmulatorOptions& options, std::FILE* out) {
  std::unique_ptr<std::FILE, FileCloser> log;
  if (!options.command_log.empty()) {
    log.reset(std::fopen(options.command_log.c_str(), "w"));
    if (!log) throw InputError(options.command_log + ": cannot create the command log: " + std::strerror(errno));
    std::fputs("t_s,seq,enable,i1_ma,i2_ma,i3_ma,i4_ma,i5_ma\n", log.get());
    std::fflush(log.get());
  }
  sim::DspEmulator emulator(options.settings);
  if (log) {
    std::FILE* file = log.get();
    emulator.onCommand([file](const hardware::protocol::Command& c, double t_s) {
      fmt::print(file, "{:.6f},{},{},{}\n", t_s, c.seq, c.enable ? 1 : 0, fmt::join(c.current_ma, ","));
      std::fflush(file);
    });
  }
  const hardware::StopSignal stop;
  fmt::print(out, "{}\n", emulator.path());
  std::fflush(out);
  while (!stop.requested()) emulator.serve(kServeSliceS);

  const sim::DspState& s = emulator.state();
  fmt::print(
      out,
      "stopped by {}: {} commands, {} replies, {} rejected frames, {} replies dropped, {} corrupted, {} delayed, "
      "{} watchdog trips; coils {}\n",
      stop.signalName(), s.commands, s.replies, s.rejected_frames, s.dropped, s.corrupted, s.delayed, s.watchdog_trips,
      s.enabled ? "enabled" : "at zero");
  std::fflush(out);
  return 0;
}

}  // namespace ferro::app
