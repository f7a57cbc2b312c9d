#pragma once
// The Slurm executor of `ferro study` (docs/slurm.md): the runs not finished yet become one
// `sbatch --array` job whose every task runs one `ferro sim` into its run's folder and writes its
// exit code beside it; `ferro study --collect DIR` reads them back.

#include <string>
#include <vector>

#include "ferro/app/study.hpp"

namespace ferro::app {

/// Writes DIR/slurm/manifest.tsv (task index, run folder, command) and DIR/slurm/study.sbatch
/// for the runs `pending` (indices into result.runs), and submits the script with
/// options.sbatch unless options.dry_run. Returns the job's id ("" when not submitted or nothing
/// was pending). Throws std::runtime_error when sbatch fails, with what it said.
std::string submitToSlurm(const StudyOptions& options, const StudyResult& result,
                          const std::vector<std::size_t>& pending);

/// `text` quoted for a POSIX shell: as it is when it is plain, else in single quotes.
std::string shellQuoted(const std::string& text);

}  // namespace ferro::app
