#!/usr/bin/env bash
# Builds the parsers' libFuzzer targets (fuzz/) with clang in build-fuzz and runs each for a
# bounded time on a seed corpus of the project's own files, with a per-input time and memory
# limit. Any crash, uncaught exception, sanitizer report, hang or memory blow-up fails the
# script and leaves the input in build-fuzz/findings/. Writes each target's executions per
# second and inputs tried to build-fuzz/fuzz-stats.txt (docs/inputs.md quotes them).
#
# FERRO_FUZZ_SECONDS (default 10) is each target's run time: the eight targets and their build
# take about 160 s on the CI's two cores (its 30 minutes, docs/status.md).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${FERRO_FUZZ_SECONDS:-10}
# Per input: a parse takes milliseconds; seconds or a gigabyte is a finding, not slowness.
timeout_s=5
rss_limit_mb=1024
build="$root/build-fuzz"

if ! command -v clang++ > /dev/null || ! command -v clang > /dev/null; then
  echo "fuzz: clang++ is missing (scripts/setup.sh installs clang and libfuzzer-14-dev)" >&2
  exit 1
fi
mkdir -p "$build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_C_FLAGS_RELEASE=-O1 -DNDEBUG" "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" -DFERRO_FUZZ=ON > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j "$(nproc)" --target ferro_fuzzers

# target -> its seeds: the project's own files of that kind.
declare -A seeds=(
  [scenario_fuzz]="$root/scenarios/*.yaml $root/fuzz/seeds/scenario/*"
  [rig_fuzz]="$root/config/rig-paper.yaml $root/fuzz/seeds/rig/*"
  [settings_fuzz]="$root/config/controllers.yaml"
  [measurement_csv_fuzz]="$root/fuzz/seeds/measurement_csv/*"
  [field_file_fuzz]="$root/fuzz/seeds/field_file/*"
  [coil_frame_fuzz]="$root/fuzz/seeds/coil_frame/*"
  [firmware_frame_fuzz]="$root/fuzz/seeds/firmware_frame/*"
  [motion_log_fuzz]="$root/fuzz/seeds/motion_log/*"
)
mkdir -p "$build/findings"
stats="$build/fuzz-stats.txt"
printf '%-22s %10s %12s %8s %s\n' target "exec/s" inputs seconds corpus > "$stats"
for target in scenario_fuzz rig_fuzz settings_fuzz measurement_csv_fuzz field_file_fuzz coil_frame_fuzz \
    firmware_frame_fuzz motion_log_fuzz; do
  corpus="$build/corpus/$target"
  mkdir -p "$corpus"
  # shellcheck disable=SC2086 # the seeds are globs
  cp ${seeds[$target]} "$corpus/"
  log="$build/$target.log"
  echo "fuzz: $target for ${seconds} s"
  if ! "$build/fuzz/$target" -max_total_time="$seconds" -timeout="$timeout_s" -rss_limit_mb="$rss_limit_mb" \
      -print_final_stats=1 -artifact_prefix="$build/findings/$target-" "$corpus" > "$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "fuzz: $target found a problem; the input is in $build/findings/" >&2
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  printf '%-22s %10s %12s %8s %s\n' "$target" "$rate" "$runs" "$seconds" "$(ls "$corpus" | wc -l) inputs" >> "$stats"
done
cat "$stats"
