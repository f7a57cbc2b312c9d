#pragma once
// Where a command writes, checked before anything is opened, sent or written: an output folder
// that is a file, cannot be made or cannot be written, two outputs that are one file, or a
// derived path that a symbolic link would take outside its folder is bad input (exit 2).

#include <filesystem>
#include <string>
#include <vector>

namespace ferro::app {

/// Creates `dir` and its parents when missing. Throws InputError naming `dir`
/// (and `option`, the argument it came from) when it is not a writable directory.
void prepareOutputDir(const std::string& dir, const std::string& option);

/// Throws InputError when `file`'s folder does not exist or cannot be written, or
/// `file` is a directory.
void requireWritableFile(const std::string& file, const std::string& option);

struct NamedPath {
  std::string option;
  std::string path;
};
/// Throws InputError when two of the paths (empty ones skipped) are the same file.
void requireDistinctPaths(const std::vector<NamedPath>& paths);

/// Before a command reads and fits: every output (empty ones skipped) its own file, and none of
/// them one of the inputs — so that a fit never writes over what it was given (a log, a
/// measurement, an image). Throws InputError naming both.
void requireOutputsApartFromInputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

/// `dir / relative`, or InputError when it does not resolve inside `dir` (`..`, an
/// absolute path, or a symbolic link on the way that points elsewhere). `dir` must exist.
std::filesystem::path pathInside(const std::filesystem::path& dir, const std::filesystem::path& relative);

}  // namespace ferro::app
