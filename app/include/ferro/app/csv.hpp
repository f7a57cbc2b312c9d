#pragma once
// The one CSV helper: splitting a line of the CSV files Ferro reads (measurements, and the
// logs in tests) and quoting a field of those it writes (a study's results.csv). Ferro's own
// files hold numbers and plain names; only written text that may hold a comma is quoted.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ferro::app {

/// The fields of one line, split at every comma, as they are (no trimming, no unquoting); a
/// line ending in a comma ends with an empty field, an empty line is no field.
std::vector<std::string> splitCsvLine(std::string_view line);

/// `text` without the blanks (spaces, tabs, a CR) around it.
std::string trimmedCsvField(std::string_view text);

/// The fields of one line as splitCsvLine gives them, each trimmed: what a hand-edited file's
/// reader wants (`1, 0.5` reads as `1,0.5`).
std::vector<std::string> splitTrimmedCsvLine(std::string_view line);

/// The field as a finite number when all of it is one (strtod's syntax), otherwise nothing:
/// the caller names the file, line and column.
std::optional<double> csvNumber(const std::string& field);

/// `text` as one field: as it is, or in double quotes (a quote doubled) when it holds a comma,
/// a quote or a newline; a newline becomes a space, so that a record stays on one line.
std::string csvQuoted(std::string_view text);

}  // namespace ferro::app
