#!/usr/bin/env bash
# `ferro study --sweep ... --executor slurm` on a real single-node Slurm (scripts/slurm/local_slurm.sh,
# docs/slurm.md): a sweep of 8 runs (2 x 2 varied plant keys x 2 controllers) submitted with
# sbatch as one array job, waited for with squeue, collected with `ferro study --collect`; the
# results must be those of the same sweep on the local executor, run by run.
#
# usage: sweep_on_slurm.sh FERRO WORK_DIR
# Exit: 0 passed; 77 skipped, only when Slurm could not start here; anything else failed.
set -euo pipefail

ferro=$(realpath "$1")
work=$2
# shellcheck source=tests/slurm/local_slurm_fixture.sh
source "$(dirname "$0")/local_slurm_fixture.sh"
readonly job_wait_s=240
me=$(basename "$0")
started=$SECONDS

rm -rf "$work"
mkdir -p "$work"
failed() {
  echo "$me: FAILED: $*" >&2
  for log in "$slurm_dir"/log/slurmctld.log "$slurm_dir"/log/slurmd.log "$work"/slurm-study/slurm/logs/*.log; do
    [ -s "$log" ] || continue
    echo "--- last lines of $log:" >&2
    tail -n 10 "$log" >&2
  done
  exit 1
}

start_local_slurm

cd "$work"
cat >circle.yaml <<'YAML'
name: sweep-circle
duration_s: 2
settle_s: 0.5
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: tangential, sigma: 1.8}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 3}
YAML
cat >sweep.yaml <<'YAML'
scenarios: [circle.yaml]
controllers: [nmpc, pid]
seeds: 1
vary:
  plant.calibration_error: [0.0, 0.1]
  plant.true_rig.droplet.drag_n_s_per_m: [0.6e-3, 1.6e-3]
YAML

submitted=$("$ferro" study --sweep sweep.yaml --out slurm-study --executor slurm --no-camera) ||
  failed "ferro study --executor slurm: $submitted"
echo "$submitted"
job=$(sed -n 's/^submitted Slurm job \([0-9]*\):.*/\1/p' <<<"$submitted")
[ -n "$job" ] || failed "no job id in: $submitted"
[ "$(cat slurm-study/slurm/job_id)" = "$job" ] || failed "slurm-study/slurm/job_id is not $job"

deadline=$((SECONDS + job_wait_s))
seen_running=0
while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
  [ -n "$(squeue -h -j "$job" -t RUNNING -o %i 2>/dev/null)" ] && seen_running=1
  [ $SECONDS -lt $deadline ] || failed "job $job still in the queue after ${job_wait_s} s: $(squeue -h -j "$job")"
  sleep 1
done
[ $seen_running -eq 1 ] || echo "$me: note: the job's tasks were never seen running (they ran between looks)"
logs=$(find slurm-study/slurm/logs -name "${job}_*.log" | wc -l)
[ "$logs" -eq 8 ] || failed "expected 8 array task logs of job $job, found $logs"

collected=$("$ferro" study --collect slurm-study --no-plots 2>&1) || failed "ferro study --collect: $collected"
echo "$collected"
grep -q "collected 8 of 8 runs" <<<"$collected" || failed "not every run collected: $collected"
[ "$(wc -l <slurm-study/results.csv)" -eq 9 ] || failed "results.csv has not 8 rows"
grep -q "## Degradation with each varied key" slurm-study/report.md || failed "report.md has no degradation section"

# The same sweep here: the same results, run by run (the solver's budget is virtual).
"$ferro" study --sweep sweep.yaml --out local-study --no-camera --no-plots >/dev/null || failed "the local sweep failed"
# Every column but the timings (solve and cycle times, deadline misses: this machine's clock).
metrics() { cut -d, -f1-22,28-29 "$1"; }
if ! diff <(metrics local-study/results.csv) <(metrics slurm-study/results.csv) >metrics.diff; then
  failed "the Slurm runs' results differ from the local ones: $(head -n 5 metrics.diff)"
fi
echo "$me: passed in $((SECONDS - started)) s: job $job, 8 array tasks, results as on the local executor"
