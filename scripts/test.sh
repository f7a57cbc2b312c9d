#!/usr/bin/env bash
# Set up, build, and run the whole test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure -j "$(nproc)" --timeout 600
# The closed-loop timing check (docs/benchmarks.md): the paper scenarios with both controllers,
# camera in the loop, each run cut to 30 s so that it takes about a minute on 2 cores. Fails when
# a cycle missed its deadline or the NMPC's p99 solve exceeds half the 20 ms cycle.
cd "$root"
"$root/build/app/ferro" bench --check --max-duration-s 30 --json "$root/build/bench.json" --out "$root/build/bench-runs"
