#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer: the last step of
# scripts/test.sh, so of CI. Built with clang in build-asan at -O1 (the sanitizers' own advice:
# faster to build and run than -O2/-O3, still optimised enough for the closed loops; clang builds
# this tree about a third faster than GCC), and only what the tests need: target ferro_tests, the
# test executables; no benchmark, no fuzz target. Any finding fails the step: ASan stops at its
# first report, UBSan is compiled with -fno-sanitize-recover=all and run with halt_on_error=1, and
# leaks are errors but for the third-party ones tests/support/lsan.supp names (tests/CMakeLists.txt).
#
# The library suites run here, not the app suite (FERRO_TEST_SUITES): CI's 30 minutes. Its
# command-line runs and closed loops are half the sanitizer pass's build and test time, and what
# of the app is exposed to bad input — the scenario, rig, settings, measurement, field and motion
# files it parses, the serial frames — is fuzzed under the same two sanitizers by scripts/fuzz.sh.
# The normal pass runs every suite.
#
# Left out too, because they are long closed loops or judge wall-clock time, which the sanitizers
# slow several times over (they fail on time, not on memory; the normal pass runs them all):
#   skip below, each with its reason (docs/inputs.md, "Sanitizers").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
skip=(
  # CI's 30 minutes: the longest numeric fits and coil checks, 50-90 s each under the sanitizers.
  # The same code runs under them in their suites' shorter tests (MotionFitTest's ideal-plant and
  # per-coil-gain fits, CameraCalibrationTest's refusals and tilted view, CoilCheckTest's wired,
  # dead-coil and reversed-pair checks).
  'MotionFitTest.RecoversDragAndForceWithinFivePercentOnTheFullPlant'
  'CameraCalibrationTest.RecoversTheDishPlanesScaleRotationAndCentreAndTheLens'
  'CoilCheckTest.OnAFloorThatPinsTheDropletRampedPulsesFindEveryCoil'
  'CoilCheckTest.TwoSwappedCoilsAndAReversedOneAreFoundOverSeeds'
)
# A parameterised test's name ends in the "# GetParam() = ..." gtest_discover_tests adds.
pattern="^($(IFS='|'; echo "${skip[*]}"))( +# GetParam.*)?\$"
# A build folder configured with another compiler cannot be switched: it is started afresh.
if [ -f "$build/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang++$' "$build/CMakeCache.txt"; then
  rm -rf "$build"
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_C_FLAGS_RELEASE=-O1 -DNDEBUG" "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" -DFERRO_SANITIZE=address,undefined \
  -DFERRO_BUILD_BENCH=OFF "-DFERRO_TEST_SUITES=model;control;mpc;tasks;estimation;hardware;firmware;sim;console" \
  > /dev/null
cmake --build "$build" -j "$(nproc)" --target ferro_tests
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600 -E "$pattern"
