#pragma once
// A first pass over YAML text that builds nothing: it refuses, before yaml-cpp builds a node
// tree (≈ 0.5 kB per node), text with too many nodes or too deep a nesting, and anchors and
// aliases (which could make one small file stand for a huge or cyclic tree).

#include <string>

namespace ferro {

/// Throws ConfigError(label, ...) for text beyond bounds::kMaxYamlNodes or kMaxYamlDepth, with
/// aliases, or that is not YAML.
void checkYamlShape(const std::string& text, const std::string& label);

}  // namespace ferro
