#!/usr/bin/env bash
# How reliable `ferro check-rig` is (docs/bring-up.md, "How reliable"): the check on the simulated
# rig over plant seeds 1..N (each seed its own coil strengths, disturbance force and camera
# noise) for four set-ups, counting exact verdicts — a correct rig passed, and a mis-wired one
# (coils 2 and 3 swapped, coil 4 reversed) named with exactly those two findings — on one plant
# profile (ideal, or paper: a floor that pins the droplet), the pulses up to CURRENT_A.
# Usage: scripts/check_rig_reliability.sh [SEEDS] [OUT_DIR] [PROFILE] [CURRENT_A]
#        (defaults 20, build/check-rig-reliability, paper, 1.5)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seeds=${1:-20}
out=${2:-$root/build/check-rig-reliability}
profile=${3:-paper}
current_a=${4:-1.5}
ferro=$root/build/app/ferro
mkdir -p "$out"
scenario() {  # NAME DROPLET_MM PLANT_EXTRA
  cat > "$out/$1.yaml" <<YAML
name: $1
duration_s: 1
task: {kind: track, path: {kind: circle, center_mm: [0, 0], diameter_mm: 10, omega_rad_s: 0.2}}
initial: {droplet_mm: $2}
plant: {profile: $profile, seed: 5$3}
YAML
}
# The shipped scenario, 13.2 mm out towards coil 1, on the profile asked for.
sed "s/profile: [a-z]*/profile: $profile/" "$root/scenarios/paper-circle-w02-none.yaml" > "$out/shipped.yaml"
scenario right '[0, 0]' ''
scenario wrong '[0, 0]' ', swapped_coils: [[2, 3]], inverted_coils: [4]'
scenario wrong-off '[6, -4]' ', swapped_coils: [[2, 3]], inverted_coils: [4]'
passes() { "$ferro" check-rig --sim "$1" --seed "$2" --current-a "$current_a" > "$out/last.txt" 2>&1 && grep -q "check passed" "$out/last.txt"; }
found_exactly() {
  local code=0
  "$ferro" check-rig --sim "$1" --seed "$2" --current-a "$current_a" > "$out/last.txt" 2>&1 || code=$?
  [ "$code" = 1 ] && [ "$(grep -cE '^(numbering|polarity):' "$out/last.txt")" = 2 ] &&
    grep -q "channels 2 and 3 drive each other's coils" "$out/last.txt" &&
    grep -q "the coil on channel 4 (coil 4 (216 deg)) is wired the other way round" "$out/last.txt"
}
right=0; shipped=0; wrong=0; off=0
for seed in $(seq 1 "$seeds"); do
  passes "$out/right.yaml" "$seed" && right=$((right + 1)) || { echo "== right, seed $seed"; cat "$out/last.txt"; }
  passes "$out/shipped.yaml" "$seed" && shipped=$((shipped + 1)) ||
    { echo "== 13.2 mm out, seed $seed"; cat "$out/last.txt"; }
  found_exactly "$out/wrong.yaml" "$seed" && wrong=$((wrong + 1)) || { echo "== wrong, seed $seed"; cat "$out/last.txt"; }
  found_exactly "$out/wrong-off.yaml" "$seed" && off=$((off + 1)) || { echo "== wrong-off, seed $seed"; cat "$out/last.txt"; }
done
echo "profile $profile, pulses up to $current_a A"
echo "wired as the rig file, droplet at the centre: passed $right of $seeds"
echo "wired as the rig file, droplet 13.2 mm out (scenarios/paper-circle-w02-none.yaml): passed $shipped of $seeds"
echo "coils 2 and 3 swapped, coil 4 reversed, droplet at the centre: found exactly $wrong of $seeds"
echo "the same, droplet at (6, -4) mm: found exactly $off of $seeds"
