#include "ferro/app/output_paths.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

#include "ferro/model/input_error.hpp"
#include "ferro/model/input_file.hpp"

namespace ferro::app {
namespace fs = std::filesystem;

namespace {

std::string named(const std::string& option, const std::string& path) {
  return (option.empty() ? "" : option + " ") + quoteExcerpt(path);
}

/// The path with every existing part resolved (links followed), the rest appended as given.
fs::path resolved(const fs::path& path) {
  std::error_code error;
  const fs::path absolute = fs::absolute(path, error);
  const fs::path result = fs::weakly_canonical(error ? path : absolute, error);
  return error ? absolute.lexically_normal() : result;
}

bool startsWith(const fs::path& path, const fs::path& prefix) {
  auto p = path.begin();
  for (auto q = prefix.begin(); q != prefix.end(); ++q, ++p) {
    if (q->empty()) continue;  // the trailing "" of a path ending in a separator
    if (p == path.end() || *p != *q) return false;
  }
  return true;
}

}  // namespace

void prepareOutputDir(const std::string& dir, const std::string& option) {
  if (dir.empty()) throw InputError(option + ": expected a folder, got an empty path");
  std::error_code error;
  if (fs::exists(dir, error) && !fs::is_directory(dir, error)) {
    throw InputError(named(option, dir) + ": exists and is not a folder");
  }
  fs::create_directories(dir, error);
  if (error) throw InputError(named(option, dir) + ": cannot create the folder: " + error.message());
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw InputError(named(option, dir) + ": cannot write in the folder: " + std::strerror(errno));
  }
}

void requireWritableFile(const std::string& file, const std::string& option) {
  std::error_code error;
  if (fs::is_directory(file, error)) throw InputError(named(option, file) + ": is a folder, expected a file");
  const fs::path parent = fs::path(file).parent_path().empty() ? fs::path(".") : fs::path(file).parent_path();
  if (!fs::is_directory(parent, error)) {
    throw InputError(named(option, file) + ": its folder " + quoteExcerpt(parent.string()) + " does not exist");
  }
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    throw InputError(named(option, file) + ": cannot write in its folder: " + std::strerror(errno));
  }
}

void requireDistinctPaths(const std::vector<NamedPath>& paths) {
  for (std::size_t i = 0; i < paths.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (paths[i].path.empty() || paths[j].path.empty()) continue;
      if (resolved(paths[i].path) == resolved(paths[j].path)) {
        throw InputError(named(paths[j].option, paths[j].path) + " and " + paths[i].option +
                         " are the same file; give each output its own");
      }
    }
  }
}

void requireOutputsApartFromInputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  requireDistinctPaths(outputs);
  for (const NamedPath& output : outputs) {
    for (const NamedPath& input : inputs) {
      if (output.path.empty() || input.path.empty()) continue;
      if (resolved(output.path) == resolved(input.path)) {
        throw InputError(named(output.option, output.path) + " is the " + input.option +
                         " it would be made from; write it elsewhere");
      }
    }
  }
}

fs::path pathInside(const fs::path& dir, const fs::path& relative) {
  const fs::path base = resolved(dir);
  const fs::path target = resolved(dir / relative);
  if (relative.is_absolute() || !startsWith(target, base) || target == base) {
    throw InputError(quoteExcerpt((dir / relative).string()) + ": resolves to " + quoteExcerpt(target.string()) +
                     ", outside the output folder " + quoteExcerpt(base.string()));
  }
  return dir / relative;
}

}  // namespace ferro::app
