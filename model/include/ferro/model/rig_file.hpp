#pragma once
// Writing a rig file (docs/rig.md): what `ferro calibrate-camera` and `ferro identify` produce
// from the rig they started with and what they measured. parseRig reads the text back to the
// same Rig, every number within 15 significant digits.

#include <string>
#include <vector>

#include "ferro/model/rig.hpp"

namespace ferro {

/// The rig as YAML text, with `comment` lines (without '#') at the top. A calibrated field
/// map's file is named relative to `folder`, the folder the text will be saved in.
std::string rigText(const Rig& rig, const std::vector<std::string>& comment, const std::string& folder);
/// Writes rigText to `file`. Throws ConfigError when the file cannot be written.
void saveRigFile(const std::string& file, const Rig& rig, const std::vector<std::string>& comment);

}  // namespace ferro
