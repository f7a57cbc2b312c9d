#include "ferro/app/dsp_emulator_command.hpp"

#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "ferro/hardware/stop_signal.hpp"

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
    if (!log) throw std::invalid_argument(options.command_log + ": cannot create the command log: " + std::strerror(errno));
    std::fputs("t_s,seq,enable,i1_ma,i2_ma,i3_ma,i4_ma,i5_ma\n", log.get());
    std::fflush(log.get());
  }
  sim::DspEmulator emulator(options.settings);
  if (log) {
    std::FILE* file = log.get();
    emulator.onCommand([file](const hardware::protocol::Command& c, double t_s) {
      std::fprintf(file, "%.6f,%u,%d", t_s, static_cast<unsigned>(c.seq), c.enable ? 1 : 0);
      for (std::int16_t ma : c.current_ma) std::fprintf(file, ",%d", static_cast<int>(ma));
      std::fputc('\n', file);
      std::fflush(file);
    });
  }
  const hardware::StopSignal stop;
  std::fprintf(out, "%s\n", emulator.path().c_str());
  std::fflush(out);
  while (!stop.requested()) emulator.serve(kServeSliceS);

  const sim::DspState& s = emulator.state();
  std::fprintf(out,
               "stopped by %s: %lld commands, %lld replies, %lld rejected frames, %lld replies dropped, %lld corrupted, "
               "%lld delayed, %lld watchdog trips; coils %s\n",
               stop.signalName(), static_cast<long long>(s.commands), static_cast<long long>(s.replies),
               static_cast<long long>(s.rejected_frames), static_cast<long long>(s.dropped),
               static_cast<long long>(s.corrupted), static_cast<long long>(s.delayed),
               static_cast<long long>(s.watchdog_trips), s.enabled ? "enabled" : "at zero");
  std::fflush(out);
  return 0;
}

}  // namespace ferro::app
