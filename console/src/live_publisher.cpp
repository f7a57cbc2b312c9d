#include "ferro/console/live_publisher.hpp"

namespace ferro::console {

void LivePublisher::onCycle(const hardware::CycleReport& report) {
  next_.onCycle(report);
  fallbacks_ += report.command.fallback ? 1 : 0;
  overruns_ += report.overrun ? 1 : 0;
  dropped_frames_ += report.frame != nullptr ? report.frame->dropped_before : 0;
  const auto fill = [&](LiveSnapshot& s) {
    fillSnapshot(report, driver_.status(), tasks_.taskId(), s);
    s.fallbacks = fallbacks_;
    s.overruns = overruns_;
    s.dropped_frames = dropped_frames_;
  };
  fill(handoff_.back());
  handoff_.publish();
  if (report.frame == nullptr) return;
  if (LiveSnapshot* slot = recording_.slotToFill()) {
    fill(*slot);
    recording_.commit();
  }
}

}  // namespace ferro::console
