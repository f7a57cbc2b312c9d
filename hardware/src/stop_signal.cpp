#include "ferro/hardware/stop_signal.hpp"

#include <atomic>
#include <stdexcept>

#include "ferro/hardware/rig_loop.hpp"

namespace ferro::hardware {
namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
constexpr int kCount = static_cast<int>(sizeof kSignals / sizeof kSignals[0]);

volatile std::sig_atomic_t g_signal = 0;
std::atomic<bool> g_installed{false};

extern "C" void onStopSignal(int signal) { g_signal = signal; }

}  // namespace

StopSignal::StopSignal() {
  static_assert(kCount == kSignalCount, "one saved handler per signal");
  if (g_installed.exchange(true)) throw std::logic_error("StopSignal: only one may exist at a time");
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  for (int i = 0; i < kCount; ++i) sigaction(kSignals[i], &action, &previous_[i]);
}

StopSignal::~StopSignal() {
  for (int i = 0; i < kCount; ++i) sigaction(kSignals[i], &previous_[i], nullptr);
  g_installed = false;
}

bool StopSignal::requested() const { return g_signal != 0; }

StopReason StopSignal::reason() const { return StopReason::kSignal; }

int StopSignal::signal() const { return g_signal; }

const char* StopSignal::signalName() const {
  switch (g_signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "no signal";
  }
}

}  // namespace ferro::hardware
