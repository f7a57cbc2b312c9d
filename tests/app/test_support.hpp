#pragma once
// Helpers shared by the app tests: temporary directories, a short scenario file, reading the
// files a run writes (split with the app's own splitCsvLine), and running the real `ferro` program.

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "ferro/app/csv.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/config_error.hpp"

namespace ferro::app::testing {

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The whole of a file ("" when it cannot be read).
inline std::string readAll(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// `text` with its first `from` replaced by `to`; the test fails when `text` has none.
inline std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? text : text.replace(pos, from.size(), to);
}

/// The scenario `text` is refused as "bad.yaml" with a ConfigError naming `key` and saying `expected`.
inline void expectScenarioRefused(const std::string& text, const std::string& key, const std::string& expected) {
  try {
    parseScenario(text, "bad.yaml");
    ADD_FAILURE() << "accepted " << text;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("ferro_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

/// Writes dir/s.yaml: `duration_s` of the paper circle at 0.4 rad/s in tangential mode.
inline std::string writeShortCircle(const std::filesystem::path& dir, const std::string& name, double duration_s) {
  return writeFile(dir / "s.yaml", "name: " + name + "\nduration_s: " + std::to_string(duration_s) + R"(
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.4}
  deformation: {mode: tangential, sigma: 2.0}
initial: {droplet_mm: [13.2, 0]}
)");
}

inline std::vector<std::string> lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) all.push_back(line);
  return all;
}

/// The columns of a log row by header name.
struct LogRow {
  std::vector<std::string> header, cells;
  const std::string& operator[](const std::string& name) const {
    return cells.at(static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin()));
  }
  bool currentsAreZero() const {
    for (const char* i : {"i1_a", "i2_a", "i3_a", "i4_a", "i5_a"}) {
      if (std::stod((*this)[i]) != 0.0) return false;
    }
    return true;
  }
};

struct ProcessResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// Runs `ferro ARGS` with standard input from /dev/null and collects its exit code and output.
inline ProcessResult runFerro(const std::string& args) {
  ProcessResult result;
  const std::string command = std::string(FERRO_BINARY) + " " + args + " < /dev/null 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) result.output += buffer.data();
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace ferro::app::testing
