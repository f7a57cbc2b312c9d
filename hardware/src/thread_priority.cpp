#include "ferro/hardware/thread_priority.hpp"

#include <cstring>
#include <stdexcept>

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

namespace ferro::hardware {

std::string ThreadScheduling::describe() const {
  if (realtime) return fmt::format("SCHED_FIFO {}", priority);
  return problem.empty() ? std::string("SCHED_OTHER") : fmt::format("SCHED_OTHER ({})", problem);
}

ThreadScheduling runAtRealtimePriority(int priority) {
  if (priority < 0 || priority > kMaxRealtimePriority) {
    throw std::invalid_argument(
        fmt::format("loop priority: expected 0 (normal scheduling) to {}, got {}", kMaxRealtimePriority, priority));
  }
  ThreadScheduling outcome;
  if (priority == 0) return outcome;
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error != 0) {
    outcome.problem = fmt::format("SCHED_FIFO {} refused: {}", priority, std::strerror(error));
    return outcome;
  }
  outcome.realtime = true;
  outcome.priority = priority;
  return outcome;
}

void runAtNormalPriority(int nice) {
  sched_param param{};
  param.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
  // On Linux a nice value belongs to the thread (its kernel task), not to the process. Below 0
  // needs CAP_SYS_NICE, as SCHED_FIFO does: refused, the thread keeps nice 0.
  if (nice != 0) ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), nice);
}

}  // namespace ferro::hardware
