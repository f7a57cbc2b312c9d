#pragma once
// Strict reading of one YAML mapping: every key read is checked for type and range, and
// finish() rejects keys nobody asked for, so a misspelt key is an error and never a silent default.

#include <array>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "ferro/model/types.hpp"

namespace ferro {

class YamlSection {
 public:
  /// `file` names the source in messages; `path` is the dotted key of this mapping ("" = root).
  YamlSection(YAML::Node node, std::string file, std::string path);

  /// Parses a whole file (or YAML text, `label` naming it in messages) into its root section,
  /// within the bounds of ferro/model/input_bounds.hpp. A key given twice or one that is not
  /// plain text is an error in every mapping.
  static YamlSection fromFile(const std::string& file);
  static YamlSection fromText(const std::string& text, const std::string& label);

  bool has(const std::string& key) const;
  /// Every key of this mapping, in file order (for open-ended sections).
  std::vector<std::string> keys() const;

  double number(const std::string& key, double min, double max);
  double number(const std::string& key, double min, double max, double fallback);
  int integer(const std::string& key, int min, int max);
  int integer(const std::string& key, int min, int max, int fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string text(const std::string& key);
  std::string text(const std::string& key, const std::string& fallback);
  /// A list of strings.
  std::vector<std::string> texts(const std::string& key);
  /// A list of values of any form, for a caller that reads each one by its own rules.
  std::vector<YAML::Node> values(const std::string& key);
  /// A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::vector<std::string>& choices);
  std::string choice(const std::string& key, const std::vector<std::string>& choices, const std::string& fallback);
  Vec2 vec2(const std::string& key, double min, double max);
  std::vector<double> numbers(const std::string& key, double min, double max);
  std::vector<int> integers(const std::string& key, int min, int max);
  std::vector<Vec2> points(const std::string& key, double min, double max);
  /// A list of pairs of whole numbers, e.g. [[2, 3], [1, 5]].
  std::vector<std::array<int, 2>> integerPairs(const std::string& key, int min, int max);

  /// A nested mapping; `section(key)` requires it, check has() for optional ones.
  YamlSection section(const std::string& key);
  /// A list of mappings (`key[0]`, `key[1]`, ... in messages); every item must be a mapping.
  std::vector<YamlSection> sections(const std::string& key);

  /// Counts `key` as one this section knows, given or not: an optional key read another way
  /// (finish() then suggests it for a slip).
  void allow(const std::string& key) { read_.insert(key); }

  /// Throws ConfigError naming the first key that was never read, and the key read that it is
  /// likely a slip for. (A required key that is missing is reported as the typo it likely is.)
  void finish() const;

  const std::string& file() const { return file_; }
  std::string keyPath(const std::string& key) const;
  /// Throws a ConfigError for `key` with the given problem.
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

 private:
  YAML::Node require(const std::string& key);
  double scalarNumber(const YAML::Node& node, const std::string& key, double min, double max) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> read_;
};

}  // namespace ferro
