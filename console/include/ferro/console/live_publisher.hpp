#pragma once
// The loop's observer when a console runs: passes every report on to the run's own observer
// (the recorder of log.csv), then copies it into the console's handoff and publishes it. Runs on
// the loop's thread; allocates nothing and never waits.

#include <cstdint>

#include "ferro/console/frame_ring.hpp"
#include "ferro/console/live_snapshot.hpp"
#include "ferro/console/task_switch.hpp"
#include "ferro/console/triple_buffer.hpp"
#include "ferro/hardware/coil_driver.hpp"
#include "ferro/hardware/rig_loop.hpp"

namespace ferro::console {

using LiveHandoff = TripleBuffer<LiveSnapshot>;

class LivePublisher final : public hardware::CycleObserver {
 public:
  /// All must outlive the publisher; `tasks` says which task is in force; `recording` takes
  /// every frame while a recording is on.
  LivePublisher(hardware::CycleObserver& next, LiveHandoff& handoff, const hardware::CoilDriver& driver,
                const TaskSwitch& tasks, FrameRing& recording)
      : next_(next), handoff_(handoff), driver_(driver), tasks_(tasks), recording_(recording) {}

  void onCycle(const hardware::CycleReport& report) override;

 private:
  hardware::CycleObserver& next_;
  LiveHandoff& handoff_;
  const hardware::CoilDriver& driver_;
  const TaskSwitch& tasks_;
  FrameRing& recording_;
  std::int64_t fallbacks_ = 0;
  std::int64_t overruns_ = 0;
  std::int64_t dropped_frames_ = 0;
};

}  // namespace ferro::console
