#include "ferro/model/yaml_section.hpp"

#include <cmath>
#include <map>

#include <fmt/format.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/input_file.hpp"
#include "ferro/model/nearest_name.hpp"
#include "yaml_shape.hpp"

namespace ferro {
namespace {

std::string rangeText(double min, double max) {
  // Enough digits that integer bounds such as the largest seed show whole.
  return fmt::format("a number in [{:.12g}, {:.12g}]", min, max);
}

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return quoteExcerpt(node.Scalar());
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

}  // namespace

YamlSection::YamlSection(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) {
    throw ConfigError(file_, path_, "expected a mapping of keys, got " + describe(node_));
  }
  // yaml-cpp keeps every pair of a mapping and looks up the first: a second value for a key
  // would be silently ignored, so it is refused here, as is a key that is not plain text.
  std::map<std::string, int> lines;
  for (const auto& entry : node_) {
    const int line = entry.first.Mark().line + 1;
    if (!entry.first.IsScalar()) {
      throw ConfigError(file_, path_,
                        fmt::format("line {}: a key must be plain text, got {}", line, describe(entry.first)));
    }
    const std::string& key = entry.first.Scalar();
    requireCleanText(key, file_, keyPath(key));
    const auto [first, fresh] = lines.emplace(key, line);
    if (!fresh) {
      fail(key, fmt::format("given twice (lines {} and {}); give each key once", first->second, line));
    }
  }
}

YamlSection YamlSection::fromFile(const std::string& file) {
  return fromText(readInputFile(file, bounds::kMaxInputFileBytes), file);
}

YamlSection YamlSection::fromText(const std::string& text, const std::string& label) {
  if (text.size() > bounds::kMaxInputFileBytes) {
    throw ConfigError(label, "", fmt::format("is over {} bytes, the most accepted", bounds::kMaxInputFileBytes));
  }
  requireTextFile(text, label);
  checkYamlShape(text, label);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(label, "", std::string("not valid YAML: ") + e.what());
  }
  return YamlSection(root, label, "");
}

std::string YamlSection::keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void YamlSection::fail(const std::string& key, const std::string& problem) const {
  throw ConfigError(file_, keyPath(key), problem);
}

bool YamlSection::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

std::vector<std::string> YamlSection::keys() const {
  std::vector<std::string> names;
  for (const auto& entry : node_) names.push_back(entry.first.Scalar());
  return names;
}

YAML::Node YamlSection::require(const std::string& key) {
  read_.insert(key);
  YAML::Node child = node_[key];
  if (!child || child.IsNull()) {
    // A misspelt required key shows up as this one missing: name the typo, not the absence.
    std::vector<std::string> unread;
    for (const std::string& k : keys()) {
      if (read_.count(k) == 0) unread.push_back(k);
    }
    const std::string typo = nearestName(key, unread);
    if (!typo.empty()) fail(typo, "unknown key; did you mean '" + key + "'?");
    if (child && child.IsNull()) fail(key, "has no value; it is required");
    fail(key, "missing; it is required");
  }
  return child;
}

double YamlSection::scalarNumber(const YAML::Node& node, const std::string& key, double min, double max) const {
  double value = 0.0;
  bool ok = node.IsScalar();
  if (ok) {
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok || !std::isfinite(value)) fail(key, "expected " + rangeText(min, max) + ", got " + describe(node));
  if (value < min || value > max) {
    fail(key, fmt::format("expected {}, got {:g}", rangeText(min, max), value));
  }
  return value;
}

double YamlSection::number(const std::string& key, double min, double max) {
  return scalarNumber(require(key), key, min, max);
}

double YamlSection::number(const std::string& key, double min, double max, double fallback) {
  return has(key) ? number(key, min, max) : (read_.insert(key), fallback);
}

int YamlSection::integer(const std::string& key, int min, int max) {
  const double value = number(key, min, max);
  if (value != std::floor(value)) fail(key, fmt::format("expected a whole number, got {}", value));
  return static_cast<int>(value);
}

int YamlSection::integer(const std::string& key, int min, int max, int fallback) {
  return has(key) ? integer(key, min, max) : (read_.insert(key), fallback);
}

bool YamlSection::boolean(const std::string& key, bool fallback) {
  if (!has(key)) {
    read_.insert(key);
    return fallback;
  }
  const YAML::Node node = require(key);
  try {
    if (node.IsScalar()) return node.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(key, "expected true or false, got " + describe(node));
}

std::string YamlSection::text(const std::string& key) {
  const YAML::Node node = require(key);
  if (!node.IsScalar()) fail(key, "expected a string, got " + describe(node));
  // Escapes in quoted YAML strings can still produce control characters or bad UTF-8.
  requireCleanText(node.Scalar(), file_, keyPath(key));
  return node.Scalar();
}

std::vector<std::string> YamlSection::texts(const std::string& key) {
  const YAML::Node node = require(key);
  if (!node.IsSequence()) fail(key, "expected a list of strings, got " + describe(node));
  std::vector<std::string> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = fmt::format("{}[{}]", key, i);
    if (!node[i].IsScalar()) fail(item, "expected a string, got " + describe(node[i]));
    requireCleanText(node[i].Scalar(), file_, keyPath(item));
    values.push_back(node[i].Scalar());
  }
  return values;
}

std::vector<YAML::Node> YamlSection::values(const std::string& key) {
  const YAML::Node node = require(key);
  if (!node.IsSequence()) fail(key, "expected a list, got " + describe(node));
  std::vector<YAML::Node> items;
  for (std::size_t i = 0; i < node.size(); ++i) items.push_back(node[i]);
  return items;
}

std::string YamlSection::text(const std::string& key, const std::string& fallback) {
  return has(key) ? text(key) : (read_.insert(key), fallback);
}

std::string YamlSection::choice(const std::string& key, const std::vector<std::string>& choices) {
  const std::string value = text(key);
  for (const auto& c : choices) {
    if (c == value) return value;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : " | ") + c;
  fail(key, "expected one of " + list + ", got " + quoteExcerpt(value));
}

std::string YamlSection::choice(const std::string& key, const std::vector<std::string>& choices,
                                const std::string& fallback) {
  return has(key) ? choice(key, choices) : (read_.insert(key), fallback);
}

std::vector<double> YamlSection::numbers(const std::string& key, double min, double max) {
  const YAML::Node node = require(key);
  if (!node.IsSequence()) fail(key, "expected a list of numbers, got " + describe(node));
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    values.push_back(scalarNumber(node[i], fmt::format("{}[{}]", key, i), min, max));
  }
  return values;
}

std::vector<int> YamlSection::integers(const std::string& key, int min, int max) {
  std::vector<int> values;
  const std::vector<double> raw = numbers(key, min, max);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] != std::floor(raw[i])) fail(fmt::format("{}[{}]", key, i), "expected a whole number");
    values.push_back(static_cast<int>(raw[i]));
  }
  return values;
}

Vec2 YamlSection::vec2(const std::string& key, double min, double max) {
  const std::vector<double> v = numbers(key, min, max);
  if (v.size() != 2) fail(key, fmt::format("expected a pair [x, y], got {} numbers", v.size()));
  return Vec2(v[0], v[1]);
}

std::vector<Vec2> YamlSection::points(const std::string& key, double min, double max) {
  const YAML::Node node = require(key);
  if (!node.IsSequence()) fail(key, "expected a list of [x, y] pairs, got " + describe(node));
  std::vector<Vec2> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = fmt::format("{}[{}]", key, i);
    const YAML::Node pair = node[i];
    if (!pair.IsSequence() || pair.size() != 2) fail(item, "expected a pair [x, y], got " + describe(pair));
    values.emplace_back(scalarNumber(pair[0], item, min, max), scalarNumber(pair[1], item, min, max));
  }
  return values;
}

std::vector<std::array<int, 2>> YamlSection::integerPairs(const std::string& key, int min, int max) {
  const YAML::Node node = require(key);
  if (!node.IsSequence()) fail(key, "expected a list of pairs like [[2, 3]], got " + describe(node));
  std::vector<std::array<int, 2>> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = fmt::format("{}[{}]", key, i);
    const YAML::Node pair = node[i];
    if (!pair.IsSequence() || pair.size() != 2) fail(item, "expected a pair of whole numbers, got " + describe(pair));
    std::array<int, 2> values_of_pair{};
    for (std::size_t j = 0; j < 2; ++j) {
      const double value = scalarNumber(pair[j], item, min, max);
      if (value != std::floor(value)) fail(item, "expected a pair of whole numbers");
      values_of_pair[j] = static_cast<int>(value);
    }
    values.push_back(values_of_pair);
  }
  return values;
}

YamlSection YamlSection::section(const std::string& key) { return YamlSection(require(key), file_, keyPath(key)); }

std::vector<YamlSection> YamlSection::sections(const std::string& key) {
  const YAML::Node node = require(key);
  if (!node.IsSequence()) fail(key, "expected a list of mappings, got " + describe(node));
  std::vector<YamlSection> items;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = fmt::format("{}[{}]", key, i);
    if (!node[i].IsMap()) fail(item, "expected a mapping {key: value, ...}, got " + describe(node[i]));
    items.emplace_back(node[i], file_, keyPath(item));
  }
  return items;
}

void YamlSection::finish() const {
  const std::vector<std::string> known(read_.begin(), read_.end());
  for (const std::string& key : keys()) {
    if (read_.count(key) != 0) continue;
    const std::string meant = nearestName(key, known);
    fail(key, meant.empty() ? "unknown key" : "unknown key; did you mean '" + meant + "'?");
  }
}

}  // namespace ferro
