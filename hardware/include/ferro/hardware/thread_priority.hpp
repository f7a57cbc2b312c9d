#pragma once
// The rig loop's thread at a real-time priority (docs/console.md, "Real time is untouched"): on a
// machine that also runs a browser, a build or anything else busy, the time-sharing scheduler
// gives the loop its fair share, not the share it needs by each deadline. Under SCHED_FIFO it
// runs whenever it is ready, ahead of every normal thread; it sleeps between cycles, so it leaves
// them the rest (and the kernel's real-time throttling keeps 5 % of each second for them even if
// it did not). Threads created by a real-time thread inherit its priority: a live camera's
// reader, started after the loop's thread is raised, is part of the loop's chain and should;
// threads that are not (the console's), or that compute for long stretches (a recording's
// decoder, whose 10-15 ms bursts kept the kernel's tty work off a CPU), put themselves back
// with runAtNormalPriority().

#include <string>

namespace ferro::hardware {

struct ThreadScheduling {
  /// The calling thread now runs under SCHED_FIFO at `priority`.
  bool realtime = false;
  int priority = 0;
  /// Why it does not, when it was asked to and the system refused (no CAP_SYS_NICE, an
  /// RLIMIT_RTPRIO too low, a container without real-time runtime); empty otherwise.
  std::string problem;
  /// "SCHED_FIFO 50", or "SCHED_OTHER" with the reason it is not real time.
  std::string describe() const;
};

/// Highest priority SCHED_FIFO offers on Linux.
constexpr int kMaxRealtimePriority = 99;

/// Puts the calling thread under SCHED_FIFO at `priority` (1..kMaxRealtimePriority); 0 leaves it
/// under the normal policy and says so. Never throws for a refusal: the thread then keeps its
/// policy and `problem` says why. Throws std::invalid_argument for a priority out of range.
ThreadScheduling runAtRealtimePriority(int priority);

/// Puts the calling thread under the normal time-sharing policy (SCHED_OTHER) at `nice`
/// (-20..19; below 0 needs the permission SCHED_FIFO needs, and is skipped without it); lowering
/// the policy is always permitted. For threads started by a real-time one that must not compete
/// with it, or must not hold a CPU for long at its priority.
void runAtNormalPriority(int nice = 0);

}  // namespace ferro::hardware
