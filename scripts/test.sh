#!/usr/bin/env bash
# Set up, build, and run the whole test suite, the bench check, and the parsers' fuzz targets
# for a bounded time (docs/inputs.md). FERRO_TEST_SANITIZERS=1 adds the suite under ASan and
# UBSan (scripts/sanitize.sh): a second full build, ≈ 32 min on this project's loaded 2-core
# VM, too long for the CI's 30 minutes as one job. Each step says how long it took.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
step() {
  local started=$SECONDS
  "$@"
  echo "test.sh: $(basename "$1") ${*:2} took $((SECONDS - started)) s"
}
step "$root/scripts/setup.sh"
step "$root/scripts/build.sh"
cd "$root/build"
step ctest --output-on-failure -j "$(nproc)" --timeout 600
# The closed-loop timing check (docs/benchmarks.md): the paper scenarios with both controllers,
# camera in the loop, each run cut to 30 s so that it takes about a minute on 2 cores. Fails when
# a cycle missed its deadline or the NMPC's p99 solve exceeds half the 20 ms cycle. Run before
# the fuzz build, on a machine not yet busy with it.
cd "$root"
step "$root/build/app/ferro" bench --check --max-duration-s 30 --json "$root/build/bench.json" --out "$root/build/bench-runs"
step "$root/scripts/fuzz.sh"
if [ "${FERRO_TEST_SANITIZERS:-0}" = 1 ]; then step "$root/scripts/sanitize.sh"; fi
