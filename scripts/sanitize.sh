#!/usr/bin/env bash
# The whole test suite again under AddressSanitizer and UndefinedBehaviorSanitizer, built in
# build-asan at -O1 (the sanitizers' own advice: faster to build and run than -O2/-O3, and
# still optimised enough for the real-time tests). Leaks in third-party libraries are
# suppressed by tests/support/lsan.supp; Ferro's own are errors. The benchmarks are not built.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cmake -S "$root" -B "$root/build-asan" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" \
  -DFERRO_SANITIZE=address,undefined -DFERRO_BUILD_BENCH=OFF > /dev/null
cmake --build "$root/build-asan" -j "$(nproc)"
cd "$root/build-asan"
# Two tests judge the NMPC's result within its wall-clock budget per solve (4.5 ms): under
# ASan a solve takes ≈ 4 times as long, and on a busy machine they fail on time, not on
# memory. They run in the normal pass; docs/inputs.md says so.
ctest --output-on-failure -j "$(nproc)" --timeout 600 \
  -E '^(BenchRunTest.BothControllersThroughTheCameraWithATinyBudgetInjected|CalibrationClosedLoopTest.NmpcOnTheCalibratedMapPerformsLikeOnTheTrueMap)$'

