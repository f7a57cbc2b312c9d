#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer: the last step of
# scripts/test.sh, so of CI. Built in build-asan at -O1 (the sanitizers' own advice: faster to
# build and run than -O2/-O3, still optimised enough for the closed loops), and only what the
# tests need: target ferro_tests, the test executables and the `ferro` program the CLI tests
# run; no benchmark, no fuzz target. Any finding fails the step: ASan stops at its first report,
# UBSan is compiled with -fno-sanitize-recover=all and run with halt_on_error=1, and leaks are
# errors but for the third-party ones tests/support/lsan.supp names (tests/CMakeLists.txt).
#
# Left out, because they are long closed loops or judge wall-clock time, which the sanitizers
# slow several times over (they fail on time, not on memory; the normal pass runs them all):
#   FERRO_SANITIZER_SKIP below, each with its reason (docs/inputs.md, "Sanitizers").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
skip=(
  # The NMPC's result within its 4.5 ms wall-clock budget per solve: under ASan a solve takes
  # about 4 times as long.
  'BenchRunTest.BothControllersThroughTheCameraWithATinyBudgetInjected'
  'CalibrationClosedLoopTest.NmpcOnTheCalibratedMapPerformsLikeOnTheTrueMap'
  # `ferro rig` on the wall clock (a recording and the DSP emulator) against the simulation:
  # slowed 4 times, the rig's NMPC meets fewer of its wall-clock budgets and tracks differently.
  'RigCliTest.RunsEndToEndAndWritesTheSameFilesAsTheSimulation'
  # CI's 30 minutes: the longest numeric fits, 45-120 s each under the sanitizers (the suite's
  # slowest quarter together). The same code runs under them in their suites' shorter tests
  # (MotionFitTest's ideal-plant and per-coil-gain fits, IdentifyCliTest, CameraCalibrationTest's
  # refusals and tilted view).
  'MotionFitTest.RecoversDragAndForceWithinFivePercentOnTheFullPlant'
  'IdentifyTest.ClosedLoopRunsGiveTheTrueDragAndForceWithinFivePercent'
  'IdentifyTest.TheProgramWritesARigFileWithTheIdentifiedDroplet'
  'IdentifyTest.ATimeConstantKnownTooPoorlyKeepsTheRigsDragAndWritesOnlyKOverKd'
  'CameraCalibrationTest.RecoversTheDishPlanesScaleRotationAndCentreAndTheLens'
  'CameraRegistrationCliTest.BadPatternsImagesAndPlaneViewsExitTwo'
  'CameraRegistrationCliTest.WritesTheRigsCameraSectionAndTheTrackerRunsOnIt'
  # CI's 30 minutes: the manipulation tasks' closed loops, 10-60 s each under the sanitizers; the
  # arrange with the NMPC stays (the task layer over both NMPCs), TaskLoopTest runs it over the PID.
  'EachKindBothControllers/ManipulationTest.CompletesWithEveryObjectInItsGoal/arrange_pid'
  'EachKindBothControllers/ManipulationTest.CompletesWithEveryObjectInItsGoal/sort_nmpc'
  'EachKindBothControllers/ManipulationTest.CompletesWithEveryObjectInItsGoal/sort_pid'
  'EachKindBothControllers/ManipulationTest.CompletesWithEveryObjectInItsGoal/separate_nmpc'
  'EachKindBothControllers/ManipulationTest.CompletesWithEveryObjectInItsGoal/separate_pid'
  'Poke/ManipulationTest.CompletesWithEveryObjectInItsGoal/poke_nmpc'
)
# A parameterised test's name ends in the "# GetParam() = ..." gtest_discover_tests adds.
pattern="^($(IFS='|'; echo "${skip[*]}"))( +# GetParam.*)?\$"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" \
  -DFERRO_SANITIZE=address,undefined -DFERRO_BUILD_BENCH=OFF > /dev/null
cmake --build "$build" -j "$(nproc)" --target ferro_tests
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600 -E "$pattern"
