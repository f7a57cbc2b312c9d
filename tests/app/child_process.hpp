#pragma once
// The real `ferro` program as a child process the test can talk to: its output read line by
// line with timeouts, signals sent to it by pid, its exit waited for with a timeout. A child
// still running when the test ends is killed, so that a failing test never leaves one behind.
// Its standard input is /dev/null (never the terminal the tests were started from), or a
// terminal the test names.

#include <cerrno>
#include <chrono>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

namespace ferro::app::testing {

class ChildProcess {
  using Clock = std::chrono::steady_clock;

 public:
  /// Starts `ferro ARGS...` with stdout and stderr on one pipe and `stdin_path` as its input.
  explicit ChildProcess(const std::vector<std::string>& args, const std::string& stdin_path = "/dev/null") {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      const int in = ::open(stdin_path.c_str(), O_RDWR);
      if (in < 0) ::_exit(126);
      ::dup2(in, STDIN_FILENO);
      ::dup2(fds[1], STDOUT_FILENO);
      ::dup2(fds[1], STDERR_FILENO);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<char*> argv;
      std::string program = FERRO_BINARY;
      argv.push_back(program.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(program.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out_ = fds[0];
  }
  ~ChildProcess() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) ::close(out_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// The next line of output (without its newline); false on timeout or end of output.
  bool readLine(std::string& line, double timeout_s) {
    const Clock::time_point deadline = after(timeout_s);
    for (;;) {
      const std::size_t end = buffer_.find('\n');
      if (end != std::string::npos) {
        line = buffer_.substr(0, end);
        buffer_.erase(0, end + 1);
        return true;
      }
      if (!readSome(deadline)) return false;
    }
  }
  /// All further output until the child closes it or the time runs out.
  std::string readAll(double timeout_s) {
    const Clock::time_point deadline = after(timeout_s);
    while (readSome(deadline)) {
    }
    std::string all;
    all.swap(buffer_);
    return all;
  }
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  /// The exit code, or -1 when the child has not exited within timeout_s (or died of a signal).
  int wait(double timeout_s) {
    const Clock::time_point deadline = after(timeout_s);
    while (running()) {
      int status = 0;
      const pid_t done = ::waitpid(pid_, &status, WNOHANG);
      if (done == pid_) {
        exited_ = true;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        break;
      }
      if (Clock::now() > deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return exit_code_;
  }

 private:
  static Clock::time_point after(double seconds) {
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  }
  bool running() const { return pid_ > 0 && !exited_; }
  bool readSome(Clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0 || out_ < 0) return false;
    pollfd p{out_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) return true;
    if (ready <= 0) return false;
    char chunk[4096];
    const ssize_t n = ::read(out_, chunk, sizeof chunk);
    if (n <= 0) return false;
    buffer_.append(chunk, static_cast<std::size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  int out_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  std::string buffer_;
};

}  // namespace ferro::app::testing
