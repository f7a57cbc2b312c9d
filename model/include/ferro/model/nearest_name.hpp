#pragma once
// The likely intended name for a misspelt one, for "did you mean ...?" in messages.

#include <string>
#include <vector>

namespace ferro {

/// Edits (insert, delete, replace, swap two neighbours) that turn `a` into `b`.
std::size_t editDistance(const std::string& a, const std::string& b);

/// The candidate closest to `name` when it is close enough to be a slip of the keyboard (at
/// most two edits, and fewer than a third of the name's length); empty when none is.
std::string nearestName(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace ferro
