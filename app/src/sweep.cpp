#include "ferro/app/sweep.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/controllers.hpp"
#include "ferro/app/input_bounds.hpp"
#include "ferro/model/yaml_section.hpp"

namespace ferro::app {
namespace {

/// A varied key's values are a handful of levels; a thousand is a file gone wrong.
constexpr std::size_t kMaxValuesPerKey = 1000;
/// Path parts are scenario keys: lower-case words with underscores.
bool isKeyPart(const std::string& part) {
  if (part.empty()) return false;
  for (char c : part) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::vector<std::string> keyParts(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) parts.push_back(part);
  if (!key.empty() && key.back() == '.') parts.emplace_back();
  return parts;
}

}  // namespace

SweepSpec loadSweep(const std::string& file) {
  YamlSection root = YamlSection::fromFile(file);
  SweepSpec spec;
  spec.file = file;
  spec.scenario_files = root.texts("scenarios");
  if (spec.scenario_files.empty()) root.fail("scenarios", "expected at least one scenario file");
  spec.controllers = root.has("controllers") ? root.texts("controllers") : std::vector<std::string>{"nmpc", "pid"};
  const std::vector<std::string>& known = controllerNames();
  for (const std::string& c : spec.controllers) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      root.fail("controllers", fmt::format("unknown controller '{}' (expected nmpc or pid)", c));
    }
  }
  spec.seeds = root.integer("seeds", 1, 1000, 1);
  if (root.has("settings")) {
    spec.settings_files = root.texts("settings");
    if (spec.settings_files.empty()) root.fail("settings", "expected at least one settings file, or no key");
  }
  if (root.has("vary")) {
    YamlSection vary = root.section("vary");
    for (const std::string& key : vary.keys()) {
      for (const std::string& part : keyParts(key)) {
        if (!isKeyPart(part)) {
          vary.fail(key, "expected a dotted path of scenario keys, e.g. plant.calibration_error");
        }
      }
      if (key == "name" || key.rfind("name.", 0) == 0) {
        vary.fail(key, "a scenario's name is what its runs are filed under; vary what it does");
      }
      SweepKey sweep_key{key, vary.values(key)};
      if (sweep_key.values.empty() || sweep_key.values.size() > kMaxValuesPerKey) {
        vary.fail(key, fmt::format("expected 1 to {} values", kMaxValuesPerKey));
      }
      for (std::size_t i = 0; i < sweep_key.values.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          if (valueText(sweep_key.values[i]) == valueText(sweep_key.values[j])) {
            vary.fail(key, fmt::format("gives {} twice", valueText(sweep_key.values[i])));
          }
        }
      }
      spec.vary.push_back(std::move(sweep_key));
    }
    if (spec.vary.empty()) root.fail("vary", "expected at least one key to vary, or no vary section");
  }
  const double runs = static_cast<double>(spec.scenario_files.size()) * static_cast<double>(spec.controllers.size()) *
                      static_cast<double>(std::max<std::size_t>(1, spec.settings_files.size())) * spec.seeds *
                      static_cast<double>(combinationCount(spec.vary));
  if (runs > static_cast<double>(bounds::kMaxStudyRuns)) {
    root.fail("vary", fmt::format("the sweep makes {:.0f} runs, more than {}, the most one study makes", runs,
                                  bounds::kMaxStudyRuns));
  }
  root.finish();
  return spec;
}

long combinationCount(const std::vector<SweepKey>& vary) {
  double count = 1.0;
  for (const SweepKey& k : vary) count *= static_cast<double>(k.values.size());
  // Beyond the study's bound the count only needs to be known as too many.
  return count > static_cast<double>(bounds::kMaxStudyRuns) ? bounds::kMaxStudyRuns + 1 : static_cast<long>(count);
}

std::vector<std::size_t> combination(const std::vector<SweepKey>& vary, long index) {
  std::vector<std::size_t> at(vary.size());
  for (std::size_t k = vary.size(); k-- > 0;) {
    const long n = static_cast<long>(vary[k].values.size());
    at[k] = static_cast<std::size_t>(index % n);
    index /= n;
  }
  return at;
}

std::string valueText(const YAML::Node& value) {
  if (value.IsScalar()) return value.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << value;
  return out.c_str();
}

std::string withValue(const std::string& yaml_text, const std::string& key, const YAML::Node& value) {
  YAML::Node root = YAML::Load(yaml_text);
  const std::vector<std::string> parts = keyParts(key);
  // yaml-cpp's operator[] on a non-const node makes the path; nodes are references into root.
  std::vector<YAML::Node> path{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = path.back()[parts[i]];
    if (next.IsDefined() && !next.IsNull() && !next.IsMap()) {
      std::string so_far;
      for (std::size_t j = 0; j <= i; ++j) so_far += (j == 0 ? "" : ".") + parts[j];
      throw std::invalid_argument(
          fmt::format("{} is not a mapping in the scenario, so it has no key {}", so_far, parts[i + 1]));
    }
    if (!next.IsMap()) next = YAML::Node(YAML::NodeType::Map);
    path.back()[parts[i]] = next;
    path.push_back(next);
  }
  path.back()[parts.back()] = YAML::Clone(value);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace ferro::app
