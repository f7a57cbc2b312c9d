# Sourced by the Slurm tests (bash): a private single-node Slurm for the test's lifetime
# (scripts/slurm/local_slurm.sh, docs/slurm.md). After `source`, `start_local_slurm` starts it in
# $slurm_dir and sources its env.sh, or exits 77 ("skipped", with the reason) when Slurm cannot
# start here; it is stopped and its folder removed on exit (KEEP_SLURM_DIR=1 keeps the folder).
# The test defines `failed MESSAGE` (print, show its logs, exit 1) before calling it.

local_slurm=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/scripts/slurm/local_slurm.sh
# /tmp, not $TMPDIR: munged wants every parent of its socket searchable by all, and unix socket
# paths are short (docs/slurm.md).
slurm_dir=$(mktemp -d /tmp/ferro-slurm.XXXXXX)
stop_local_slurm() {
  "$local_slurm" stop "$slurm_dir" || true
  [ -n "${KEEP_SLURM_DIR:-}" ] || rm -rf "$slurm_dir"
}
trap stop_local_slurm EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

start_local_slurm() {
  local rc=0
  "$local_slurm" start "$slurm_dir" || rc=$?
  if [ $rc -eq 3 ]; then
    echo "SKIPPED: slurm could not start: $(cat "$slurm_dir/start-failed.txt" 2>/dev/null || echo 'no reason given')"
    exit 77
  fi
  [ $rc -eq 0 ] || failed "local_slurm.sh start exited $rc"
  # shellcheck source=/dev/null
  source "$slurm_dir/env.sh"
}
