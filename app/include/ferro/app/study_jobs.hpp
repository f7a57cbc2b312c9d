#pragma once
// Child processes for `ferro study`, at most N at a time. Ipopt's MUMPS is not thread-safe, so
// parallel closed-loop runs are separate processes of the `ferro` program itself; each one's
// standard output and error go to a file of its own.

#include <functional>
#include <string>
#include <vector>

#include "ferro/hardware/stop_signal.hpp"

namespace ferro::app {

struct Job {
  /// The program and its arguments (argv[0] is the program's path).
  std::vector<std::string> argv;
  /// Receives the job's standard output and error; its directory must exist.
  std::string output_file;
};

struct JobOutcome {
  /// The exit code; -1 when the job could not start or died of a signal.
  int exit_code = -1;
  double wall_s = 0.0;
  /// The job ended (or could not start) and was reported; false for jobs a stop kept from running.
  bool finished = false;
};

/// The last non-empty line of a job's output file (its error message when it failed); empty
/// when there is none.
std::string lastOutputLine(const std::string& file);

/// `name` as execv needs it: itself when it holds a slash, else the first executable of that name
/// on PATH, as a shell would find it; `name` unchanged when there is none.
std::string programOnPath(const std::string& name);

/// Runs every job, at most `parallel` at once, and calls `done(index, outcome)` as each one
/// ends (in the caller's thread, one call at a time). When `stop` fires, the running jobs get
/// the signal it caught (a `ferro sim` then stops cleanly, coils zeroed, and writes its summary) and the
/// jobs not started yet are not run (never reported, `finished` false). Returns the outcomes in
/// job order. Throws std::invalid_argument when `parallel` < 1.
std::vector<JobOutcome> runJobs(const std::vector<Job>& jobs, int parallel,
                                const std::function<void(std::size_t, const JobOutcome&)>& done,
                                const hardware::StopSignal* stop = nullptr);

}  // namespace ferro::app
