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
ctest --output-on-failure -j "$(nproc)" --timeout 600
