#include "ferro/app/study_slurm.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/study_jobs.hpp"

namespace ferro::app {
namespace {

namespace fs = std::filesystem;

/// What sbatch said last, for an error message.
std::string lastSaid(const std::string& file) {
  const std::string said = lastOutputLine(file);
  return said.empty() ? "no output" : said;
}

/// Where each task's own log goes, as sbatch's option.
std::string outputOption(const fs::path& slurm_dir) {
  return "--output=" + (slurm_dir / "logs").string() + "/%A_%a.log";
}

/// The same in the script, for a hand-run `sbatch study.sbatch`; left out for a folder that
/// would need quoting, which #SBATCH lines do not read as a shell does (submitToSlurm passes it
/// on sbatch's command line too).
std::string outputLine(const fs::path& slurm_dir) {
  const std::string option = outputOption(slurm_dir);
  return shellQuoted(option) == option ? "#SBATCH " + option + "\n" : "";
}

/// The array task's script: its line of the manifest, the run, its exit code. Paths are
/// absolute, so a node that shares the file system runs it wherever Slurm starts it.
std::string batchScript(const fs::path& slurm_dir, const fs::path& workdir, std::size_t tasks) {
  return fmt::format(R"SCRIPT(#!/bin/bash
# Written by ferro study (docs/slurm.md): one `ferro sim` per array task; its run folder gets the
# run's output.txt, wall_s and exit_code, which `ferro study --collect` reads.
#SBATCH --job-name=ferro-study
#SBATCH --array=0-{tasks_max}
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
{output}set -u
cd {workdir} || exit 1
line=$(awk -F'\t' -v task="$SLURM_ARRAY_TASK_ID" '$1 == task {{ print; exit }}' {manifest})
if [ -z "$line" ]; then
  echo "task $SLURM_ARRAY_TASK_ID is not in {manifest}" >&2
  exit 1
fi
run_dir=$(printf '%s\n' "$line" | cut -f2)
command=$(printf '%s\n' "$line" | cut -f3-)
mkdir -p "$run_dir"
rm -f "$run_dir/exit_code"
started=$(date +%s.%N)
eval "$command" >"$run_dir/output.txt" 2>&1
code=$?
awk -v from="$started" -v to="$(date +%s.%N)" 'BEGIN {{ printf "%.3f\n", to - from }}' >"$run_dir/wall_s"
echo "$code" >"$run_dir/exit_code"
exit "$code"
)SCRIPT",
                     fmt::arg("tasks_max", tasks - 1), fmt::arg("output", outputLine(slurm_dir)),
                     fmt::arg("workdir", shellQuoted(workdir.string())),
                     fmt::arg("manifest", shellQuoted((slurm_dir / "manifest.tsv").string())));
}

}  // namespace

std::string shellQuoted(const std::string& text) {
  const bool plain = !text.empty() && text.find_first_not_of(
                                          "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                          "0123456789_-./=:,+@%") == std::string::npos;
  if (plain) return text;
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string submitToSlurm(const StudyOptions& options, const StudyResult& result,
                          const std::vector<std::size_t>& pending) {
  const fs::path slurm_dir = fs::absolute(fs::path(options.out_dir) / "slurm");
  fs::create_directories(slurm_dir / "logs");
  std::ofstream manifest(slurm_dir / "manifest.tsv");
  for (std::size_t task = 0; task < pending.size(); ++task) {
    const StudyRun& run = result.runs[pending[task]];
    std::string command;
    for (const std::string& arg : run.argv) command += (command.empty() ? "" : " ") + shellQuoted(arg);
    // The folder as it is (the script reads the field whole), the command quoted for the shell
    // that runs it; a tab or a line break would split the manifest's fields.
    const std::string dir = fs::absolute(fs::path(options.out_dir) / run.dir).string();
    if (dir.find_first_of("\t\n") != std::string::npos || command.find_first_of("\t\n") != std::string::npos) {
      throw std::runtime_error("--out " + options.out_dir +
                               ": a run's folder or command holds a tab or a line break, which the Slurm manifest "
                               "cannot carry");
    }
    manifest << task << '\t' << dir << '\t' << command << '\n';
  }
  if (!manifest) throw std::runtime_error((slurm_dir / "manifest.tsv").string() + ": cannot write");
  manifest.close();
  if (pending.empty()) return "";
  const fs::path script = slurm_dir / "study.sbatch";
  {
    std::ofstream out(script);
    out << batchScript(slurm_dir, fs::current_path(), pending.size());
    if (!out) throw std::runtime_error(script.string() + ": cannot write");
  }
  fs::permissions(script, fs::perms::owner_exec, fs::perm_options::add);
  if (options.dry_run) return "";

  Job job;
  job.argv = {programOnPath(options.sbatch), "--parsable", outputOption(slurm_dir), script.string()};
  if (job.argv[0].find('/') == std::string::npos) {
    throw std::runtime_error(options.sbatch +
                             ": not found on PATH; is Slurm's client installed (scripts/setup.sh "
                             "installs slurm-wlm)? --dry-run writes the script without submitting it");
  }
  job.output_file = (slurm_dir / "sbatch.out").string();
  const JobOutcome outcome = runJobs({job}, 1, nullptr, options.stop).front();
  if (outcome.exit_code != 0) {
    throw std::runtime_error(
        fmt::format("{} --parsable {} failed (exit code {}): {}; --dry-run writes the script "
                    "without submitting it",
                    options.sbatch, script.string(), outcome.exit_code, lastSaid(job.output_file)));
  }
  std::ifstream in(job.output_file);
  std::string id;
  std::getline(in, id);
  id = id.substr(0, id.find(';'));  // "id;cluster" on a federation
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error(fmt::format("{} printed no job id: {}", options.sbatch, lastSaid(job.output_file)));
  }
  std::ofstream(slurm_dir / "job_id") << id << "\n";
  return id;
}

}  // namespace ferro::app
