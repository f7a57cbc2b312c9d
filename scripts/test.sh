#!/usr/bin/env bash
# What CI runs (.ci/run): set up, check the formatting, build warning-free (-DFERRO_WERROR=ON), run the whole test
# suite, the bench check, the parsers' fuzz targets for a bounded time (docs/inputs.md), and the
# test suite again under AddressSanitizer + UndefinedBehaviorSanitizer (scripts/sanitize.sh).
# Each step says how long it took; CI's budget is 30 minutes on 2 cores (docs/status.md has the
# measured times).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
started_all=$SECONDS
step() {
  local started=$SECONDS
  "$@"
  echo "test.sh: $(basename "$1") ${*:2} took $((SECONDS - started)) s"
}
step "$root/scripts/setup.sh"
# The tree stays as .clang-format says (scripts/format.sh formats it).
step "$root/scripts/format.sh" --check
step "$root/scripts/build.sh" -DFERRO_WERROR=ON
cd "$root/build"
step ctest --output-on-failure -j "$(nproc)" --timeout 600
# The closed-loop timing check (docs/benchmarks.md): the paper scenarios with both controllers,
# camera in the loop, each run cut to 30 s so that it takes about a minute on 2 cores. Fails when
# a cycle missed its deadline or the NMPC's p99 solve exceeds half the 20 ms cycle. Run before
# the fuzz and sanitizer builds, on a machine not yet busy with them.
cd "$root"
step "$root/build/app/ferro" bench --check --max-duration-s 30 --json "$root/build/bench.json" --out "$root/build/bench-runs"
step "$root/scripts/fuzz.sh"
step "$root/scripts/sanitize.sh"
echo "test.sh: everything took $((SECONDS - started_all)) s"
