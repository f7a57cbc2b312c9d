#pragma once
// The one CSV helper: splitting a line of the CSV files Ferro reads (measurements, and the
// logs in tests) and quoting a field of those it writes (a study's results.csv). Ferro's own
// files hold numbers and plain names; only written text that may hold a comma is quoted.

#include <string>
#include <string_view>
#include <vector>

namespace ferro::app {

/// The fields of one line, split at every comma, as they are (no trimming, no unquoting); a
/// line ending in a comma ends with an empty field, an empty line is no field.
std::vector<std::string> splitCsvLine(std::string_view line);

/// `text` as one field: as it is, or in double quotes (a quote doubled) when it holds a comma,
/// a quote or a newline; a newline becomes a space, so that a record stays on one line.
std::string csvQuoted(std::string_view text);

}  // namespace ferro::app
