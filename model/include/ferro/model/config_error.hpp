#pragma once
// The one error type for bad input files: it names the file, the key and what was expected.

#include <sstream>
#include <stdexcept>
#include <string>

#include "ferro/model/input_file.hpp"

namespace ferro {

/// A number as a message shows it: six significant digits, no trailing zeros ("35", "0.02").
inline std::string messageNumber(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::string key, std::string problem)
      : std::runtime_error(file + ": " + (key.empty() ? std::string() : "key " + quoteExcerpt(key) + ": ") +
                           problem),
        file_(std::move(file)),
        key_(std::move(key)) {}

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  std::string key_;
};

}  // namespace ferro
