#include "ferro/app/study_jobs.hpp"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

namespace ferro::app {
namespace {

using Clock = std::chrono::steady_clock;

/// How often the running jobs are looked at: short against a closed-loop run's seconds.
constexpr auto kPollPeriod = std::chrono::milliseconds(20);

/// Forks and executes the job; -1 when fork fails. The child exits 127 when exec fails.
pid_t start(const Job& job) {
  const int out = ::open(job.output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0) return -1;
  std::vector<std::string> args = job.argv;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out, STDOUT_FILENO);
    ::dup2(out, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out);
  return pid;
}

struct Running {
  std::size_t index = 0;
  pid_t pid = -1;
  Clock::time_point started;
};

}  // namespace

std::string lastOutputLine(const std::string& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last;
}

std::string programOnPath(const std::string& name) {
  if (name.find('/') != std::string::npos) return name;
  const char* path = std::getenv("PATH");
  std::stringstream entries(path != nullptr ? path : "/usr/bin:/bin");
  for (std::string entry; std::getline(entries, entry, ':');) {
    const std::string candidate = (entry.empty() ? std::string(".") : entry) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return name;
}

std::vector<JobOutcome> runJobs(const std::vector<Job>& jobs, int parallel,
                                const std::function<void(std::size_t, const JobOutcome&)>& done,
                                const hardware::StopSignal* stop) {
  if (parallel < 1) throw std::invalid_argument("the number of parallel jobs must be at least 1");
  std::vector<JobOutcome> outcomes(jobs.size());
  std::vector<Running> running;
  std::size_t next = 0;
  bool interrupted = false;
  auto finish = [&](std::size_t index, JobOutcome outcome) {
    outcome.finished = true;
    outcomes[index] = outcome;
    if (done) done(index, outcome);
  };
  while (next < jobs.size() || !running.empty()) {
    if (!interrupted && stop != nullptr && stop->requested()) {
      interrupted = true;
      // The children hear what the parent heard (SIGTERM stays SIGTERM), so that each stops
      // as cleanly as it would have alone.
      const int sig = stop->signal() != 0 ? stop->signal() : SIGINT;
      for (const Running& r : running) ::kill(r.pid, sig);
    }
    while (!interrupted && next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      const Clock::time_point now = Clock::now();
      const pid_t pid = start(jobs[next]);
      if (pid < 0) {
        finish(next, JobOutcome{});
      } else {
        running.push_back(Running{next, pid, now});
      }
      ++next;
    }
    if (interrupted) next = jobs.size();
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const pid_t ended = ::waitpid(it->pid, &status, WNOHANG);
      if (ended != it->pid) {
        ++it;
        continue;
      }
      JobOutcome outcome;
      outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      outcome.wall_s = std::chrono::duration<double>(Clock::now() - it->started).count();
      const std::size_t index = it->index;
      it = running.erase(it);
      finish(index, outcome);
    }
    if (!running.empty()) std::this_thread::sleep_for(kPollPeriod);
  }
  return outcomes;
}

}  // namespace ferro::app
