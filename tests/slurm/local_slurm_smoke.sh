#!/usr/bin/env bash
# Smoke test of the private single-node Slurm (scripts/slurm/local_slurm.sh, docs/slurm.md):
# starts it in a temp dir, runs an 8-task `sbatch --array` whose tasks each sleep 1 s and write
# their task id, host and start/end times, checks the 8 files and that at least 2 tasks ran at
# the same time (select/cons_tres with CR_Core: one core per task, 2 cores here), then stops
# Slurm and checks that nothing it started is left.
#
# Exit: 0 passed; 77 skipped, only when Slurm could not start here (local_slurm.sh start exited
# 3, e.g. the packages are missing: scripts/setup.sh); anything else failed. KEEP_SLURM_DIR=1 keeps
# the temp dir (logs, slurm.conf, the tasks' files) for a look afterwards.
set -euo pipefail

# shellcheck source=tests/slurm/local_slurm_fixture.sh
source "$(dirname "$0")/local_slurm_fixture.sh"
readonly tasks=8
readonly job_wait_s=120
me=$(basename "$0")
started=$SECONDS

dir=$slurm_dir

show_logs() {
  local log
  for log in "$dir"/log/slurmctld.log "$dir"/log/slurmd.log "$dir"/out/slurm-*.log; do
    [ -s "$log" ] || continue
    echo "--- last lines of $log:" >&2
    tail -n 15 "$log" >&2
  done
}

failed() {
  echo "$me: FAILED: $*" >&2
  show_logs
  exit 1
}

start_local_slurm
mkdir "$dir/out"
cat >"$dir/task.sh" <<'EOF'
#!/usr/bin/env bash
# One array task: its id, host, and when it started and ended (after sleeping 1 s).
set -euo pipefail
out=$1
start=$(date +%s.%N)
sleep 1
end=$(date +%s.%N)
tmp=$out/.task-$SLURM_ARRAY_TASK_ID.tmp
printf '%s\n%s\n%s %s\n' "$SLURM_ARRAY_TASK_ID" "$(hostname)" "$start" "$end" >"$tmp"
mv "$tmp" "$out/task-$SLURM_ARRAY_TASK_ID.txt"
EOF
chmod +x "$dir/task.sh"

submitted=$SECONDS
job=$(sbatch --parsable --array=0-$((tasks - 1)) --job-name=ferro-smoke --time=5 \
  --chdir="$dir" --output="$dir/out/slurm-%A_%a.log" "$dir/task.sh" "$dir/out") ||
  failed "sbatch failed"
job=${job%%;*}

# Until no task of the job is queued or running (squeue shows only those), bounded.
deadline=$((SECONDS + job_wait_s))
errors=0
while :; do
  if queued=$(squeue -h -j "$job" -o %i 2>"$dir/squeue.err"); then
    [ -n "$queued" ] || break
    errors=0
  else
    errors=$((errors + 1))
    [ $errors -lt 5 ] || failed "squeue failed 5 times in a row: $(head -n 1 "$dir/squeue.err")"
  fi
  [ $SECONDS -lt $deadline ] ||
    failed "job $job not done after ${job_wait_s} s; still queued: $(echo "$queued" | tr '\n' ' ')"
  sleep 0.5
done
ran_s=$((SECONDS - submitted))

states=$(scontrol show job -o "$job" | grep -o 'JobState=[A-Z_]*' | sort | uniq -c | tr -s ' \n' ' ')
completed=$(scontrol show job -o "$job" | grep -c 'JobState=COMPLETED ' || true)
[ "$completed" -eq $tasks ] || failed "$completed of $tasks tasks COMPLETED (states:$states)"

host=$(hostname)
for ((i = 0; i < tasks; i++)); do
  file=$dir/out/task-$i.txt
  [ -f "$file" ] || failed "task $i wrote no $file"
  mapfile -t lines <"$file"
  if [ ${#lines[@]} -ne 3 ] || [ "${lines[0]}" != "$i" ] || [ "${lines[1]}" != "$host" ]; then
    failed "$file is not '$i', '$host', 'START END': $(tr '\n' '|' <"$file")"
  fi
done

# At least 2 tasks ran at the same time: the most tasks running at one task's start.
at_once=$(awk 'FNR == 3 { start[n] = $1; end[n] = $2; n++ }
  END { most = 0
    for (i = 0; i < n; i++) {
      c = 0
      for (j = 0; j < n; j++) if (start[j] <= start[i] && start[i] < end[j]) c++
      if (c > most) most = c
    }
    print most }' "$dir"/out/task-*.txt)
[ "$at_once" -ge 2 ] || failed "no 2 tasks ran at the same time (expected 2 at once on $(nproc) cores)"

"$local_slurm" stop "$dir" || failed "local_slurm.sh stop failed"
left=$(pgrep -a -f -- "$dir/" || true)
[ -z "$left" ] || failed "processes left after stop: $left"

echo "$me: passed: $tasks array tasks completed in ${ran_s} s, at most $at_once at once;" \
  "took $((SECONDS - started)) s in all"
