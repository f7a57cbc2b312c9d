#pragma once
// The input error of a file: it names the file, the key and what was expected.

#include <string>

#include "ferro/model/input_error.hpp"
#include "ferro/model/input_file.hpp"

namespace ferro {

class ConfigError : public InputError {
 public:
  ConfigError(std::string file, std::string key, std::string problem)
      : InputError(file + ": " + (key.empty() ? std::string() : "key " + quoteExcerpt(key) + ": ") + problem),
        file_(std::move(file)),
        key_(std::move(key)) {}

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  std::string key_;
};

}  // namespace ferro
