#include "ferro/model/nearest_name.hpp"

#include <algorithm>

namespace ferro {
namespace {

/// Two edits catch a doubled or dropped letter plus one more slip; beyond that a "suggestion"
/// is more often another key altogether.
constexpr std::size_t kMaxEdits = 2;
/// Short names change meaning with fewer edits: at most one edit per three characters,
/// rounded up.
constexpr std::size_t kCharactersPerEdit = 3;

}  // namespace

std::size_t editDistance(const std::string& a, const std::string& b) {
  // Optimal string alignment over three rows of the table.
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> before(m + 1), previous(m + 1), current(m + 1);
  for (std::size_t j = 0; j <= m; ++j) previous[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        current[j] = std::min(current[j], before[j - 2] + 1);
      }
    }
    std::swap(before, previous);
    std::swap(previous, current);
  }
  return previous[m];
}

std::string nearestName(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = kMaxEdits + 1;
  for (const std::string& candidate : candidates) {
    if (candidate == name) continue;
    const std::size_t d = editDistance(name, candidate);
    const std::size_t shorter = std::min(name.size(), candidate.size());
    if (d < best_distance && d * kCharactersPerEdit < shorter + kCharactersPerEdit) {
      best = candidate;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace ferro
