#!/usr/bin/env bash
# Set up, build, and run the whole test suite; then the same suite under the sanitizers and
# the parsers' fuzz targets for a bounded time (docs/inputs.md). Each step says how long it took.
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
# the sanitizer and fuzz builds, on a machine not yet busy with them.
cd "$root"
step "$root/build/app/ferro" bench --check --max-duration-s 30 --json "$root/build/bench.json" --out "$root/build/bench-runs"
step "$root/scripts/sanitize.sh"
step "$root/scripts/fuzz.sh"
