#pragma once
// A running `ferro dsp-emulator` (the reference firmware on a pseudo-terminal) for the CLI
// tests that drive coils: its terminal, and its counts once stopped. Its watchdog is a patient
// 1 s, so that a test machine busy with other tests does not look like a PC that stopped
// commanding.

#include <csignal>
#include <string>
#include <vector>

#include "app/child_process.hpp"
#include "app/test_support.hpp"

namespace ferro::app::testing {

class Emulator {
 public:
  static constexpr double kTimeoutS = 20.0;

  explicit Emulator(std::vector<std::string> args)
      : process_([&] {
          args.insert(args.begin(), "dsp-emulator");
          args.insert(args.end(), {"--watchdog-ms", "1000"});
          return args;
        }()) {
    process_.readLine(path_, kTimeoutS);
  }
  const std::string& path() const { return path_; }
  /// Stops it with SIGINT; returns what it printed after the path.
  std::string stop() {
    process_.signal(SIGINT);
    std::string out = process_.readAll(kTimeoutS);
    exit_code_ = process_.wait(kTimeoutS);
    return out;
  }
  int exitCode() const { return exit_code_; }

 private:
  ChildProcess process_;
  std::string path_;
  int exit_code_ = -1;
};

/// The emulator's command log (t_s, seq, enable, i1_ma .. i5_ma), without its header.
inline std::vector<std::vector<std::string>> commandRows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  const std::vector<std::string> all = lines(path);
  for (std::size_t i = 1; i < all.size(); ++i) rows.push_back(splitCsvLine(all[i]));
  return rows;
}

}  // namespace ferro::app::testing
