#pragma once
// The sweep's part of report.md: for each scenario and varied key, how each controller's
// success rate and error change with the key's value (the other keys and the seeds pooled), and
// the value at which each controller breaks.

#include <string>

#include "ferro/app/study.hpp"

namespace ferro::app {

/// "## Degradation" with one table per scenario and key; nothing when the study varied no key.
std::string sweepReport(const StudyResult& result, const StudyOptions& options);

}  // namespace ferro::app
